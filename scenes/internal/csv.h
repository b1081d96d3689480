// A strict reader for fibertwin's CSV tables (design.md §2): one header line, '#' comments,
// columns in any order, unknown columns ignored, every error as `file:line: message`.
#pragma once

// Private to scenes/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_SCENES
#error "scenes/internal/ is private to scenes/ and its tests: include a public header"
#endif

#include <string>
#include <vector>

namespace fibertwin::csv {

struct Row {
  long line = 0;
  std::vector<std::string> cells;
};

class Table {
 public:
  /// Reads `path`; throws InputError on an unreadable, empty or binary file, or a row whose
  /// number of cells differs from the header's.
  static Table read(const std::string& path);
  /// Parses CSV text; `origin` names it in messages.
  static Table parse(const std::string& text, const std::string& origin);

  /// Index of column `name`, or -1 when absent and not `required` (then InputError).
  int column(const std::string& name, bool required) const;
  const std::vector<Row>& rows() const { return rows_; }
  const std::string& origin() const { return origin_; }
  long header_line() const { return header_line_; }

  /// The cell as a finite number; InputError naming the line and column otherwise.
  double number(const Row& row, int column) const;
  /// The cell as an integer id.
  long integer(const Row& row, int column) const;
  const std::string& text(const Row& row, int column) const { return row.cells[column]; }

 private:
  std::string origin_;
  long header_line_ = 0;
  std::vector<std::string> header_;
  std::vector<Row> rows_;
};

/// Splits `line` on `separator` and trims spaces and tabs from every cell.
std::vector<std::string> split(const std::string& line, char separator);
/// Splits on runs of whitespace (the MOONS target files).
std::vector<std::string> split_whitespace(const std::string& line);
/// Parses a whole cell as a finite double; false for anything else ("", "nan", "1.0x").
bool parse_double(const std::string& cell, double* out);

}  // namespace fibertwin::csv
