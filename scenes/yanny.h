// A strict reader for Yanny parameter files (`.par`, SDSS): header keywords, `typedef struct`
// declarations and one row per line, with `file:line` errors like every fibertwin reader.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace fibertwin {

struct YannyRow {
  long line = 0;
  std::vector<std::string> cells;  ///< one per declared member; arrays stay as "{a b c}" text
};

struct YannyTable {
  std::string name;                  ///< the struct name, upper case (FIBERMAP, PLUGMAPOBJ)
  std::vector<std::string> members;  ///< member names in declaration order
  long line = 0;                     ///< where the typedef ends
  std::vector<YannyRow> rows;

  /// Index of member `name`; throws InputError naming the typedef when it is missing.
  int member(const std::string& origin, const std::string& name) const;
};

struct YannyFile {
  std::string origin;
  std::map<std::string, std::string> keywords;  ///< header `key value` lines
  std::map<std::string, YannyTable> tables;     ///< by upper-case struct name

  /// The table `name`; throws InputError when the file declares none.
  const YannyTable& table(const std::string& name) const;
  /// A cell as a finite number; throws InputError naming the line and member.
  double number(const YannyTable& table, const YannyRow& row, int member) const;
};

/// Reads `path`. Throws InputError on an unreadable file, an unterminated string, brace or
/// typedef, or a row whose number of values differs from its typedef's members.
YannyFile read_yanny(const std::string& path);
/// Parses Yanny text; `origin` names it in messages.
YannyFile parse_yanny(const std::string& text, const std::string& origin);

}  // namespace fibertwin
