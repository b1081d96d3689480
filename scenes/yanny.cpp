#include "scenes/yanny.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <regex>
#include <sstream>

#include "models/error.h"
#include "models/input_file.h"
#include "scenes/internal/csv.h"

namespace fibertwin {

namespace {

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// Splits a data line into values: a "quoted string" or a {braced array} is one value (quotes
// removed, braces kept); '#' outside quotes starts a comment.
std::vector<std::string> tokens(const std::string& line, const std::string& origin, long number) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '#') {
      break;
    } else if (c == '"') {
      const size_t end = line.find('"', i + 1);
      if (end == std::string::npos)
        throw InputError(origin, number, "unterminated string (a '\"' is missing)");
      out.push_back(line.substr(i + 1, end - i - 1));
      i = end + 1;
    } else if (c == '{') {
      const size_t end = line.find('}', i + 1);
      if (end == std::string::npos)
        throw InputError(origin, number, "unterminated array (a '}' is missing)");
      out.push_back(line.substr(i, end - i + 1));
      i = end + 1;
    } else {
      size_t end = i;
      while (end < line.size() && !std::isspace(static_cast<unsigned char>(line[end]))) ++end;
      out.push_back(line.substr(i, end - i));
      i = end;
    }
  }
  return out;
}

// The number of values an unbraced array member takes: its first dimension, except for char
// arrays whose last dimension is the string length.
struct Member {
  std::string name;
  size_t count = 1;
};

}  // namespace

int YannyTable::member(const std::string& origin, const std::string& wanted) const {
  for (size_t k = 0; k < members.size(); ++k)
    if (members[k] == wanted) return static_cast<int>(k);
  throw InputError(origin, line, "typedef " + name + " has no member '" + wanted + "'");
}

const YannyTable& YannyFile::table(const std::string& name) const {
  auto it = tables.find(upper(name));
  if (it == tables.end())
    throw InputError(origin, 0, "no typedef struct " + name + ": not the expected Yanny file");
  return it->second;
}

double YannyFile::number(const YannyTable& t, const YannyRow& row, int k) const {
  double v = 0;
  if (!csv::parse_double(row.cells[k], &v))
    throw InputError(
        origin, row.line,
        t.name + "." + t.members[k] + ": expected a finite number, got '" + row.cells[k] + "'");
  return v;
}

YannyFile read_yanny(const std::string& path) {
  return parse_yanny(read_input_file(path), path);
}

YannyFile parse_yanny(const std::string& text, const std::string& origin) {
  static const std::regex member_re(R"(^\s*(\w+)\s+(\w+)((\s*\[\s*\d+\s*\])*)\s*;)");
  static const std::regex dim_re(R"(\[\s*(\d+)\s*\])");
  static const std::regex end_re(R"(^\s*\}\s*(\w+)\s*;)");
  YannyFile file;
  file.origin = origin;
  std::map<std::string, std::vector<Member>> layouts;
  std::istringstream in(text);
  std::string line;
  long number = 0;
  // Inside a typedef: its kind ("struct" or "enum"), the line it began on, members so far.
  std::string inside;
  long inside_from = 0;
  std::vector<Member> members;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::smatch m;
    if (!inside.empty()) {
      if (std::regex_search(line, m, end_re)) {
        if (inside == "struct") {
          const std::string name = upper(m[1].str());
          YannyTable t;
          t.name = name;
          t.line = number;
          for (const Member& mem : members) t.members.push_back(mem.name);
          layouts[name] = members;
          file.tables[name] = std::move(t);
        }
        inside.clear();
        members.clear();
      } else if (inside == "struct" && std::regex_search(line, m, member_re)) {
        Member mem{m[2].str(), 1};
        std::vector<size_t> dims;
        const std::string d = m[3].str();
        for (std::sregex_iterator it(d.begin(), d.end(), dim_re), e; it != e; ++it)
          dims.push_back(std::stoul((*it)[1].str()));
        if (m[1].str() == "char" && !dims.empty()) dims.pop_back();
        if (!dims.empty()) mem.count = dims.front();
        members.push_back(mem);
      }
      continue;
    }
    // A typedef opens with "typedef struct {" or "typedef enum {" (the brace is not an array).
    static const std::regex typedef_re(R"(^\s*typedef\s+(\w+))");
    if (std::regex_search(line, m, typedef_re)) {
      inside = m[1].str() == "enum" ? "enum" : "struct";
      inside_from = number;
      continue;
    }
    const std::vector<std::string> tok = tokens(line, origin, number);
    if (tok.empty()) continue;
    auto layout = layouts.find(upper(tok[0]));
    if (layout == layouts.end()) {
      // A header keyword line: `key value...`.
      std::string value;
      for (size_t k = 1; k < tok.size(); ++k) value += (k > 1 ? " " : "") + tok[k];
      file.keywords[tok[0]] = value;
      continue;
    }
    // A data row: braced arrays are one value; unbraced ones take `count` values.
    YannyTable& table = file.tables[layout->first];
    YannyRow row;
    row.line = number;
    size_t k = 1;
    for (const Member& mem : layout->second) {
      if (k >= tok.size()) break;
      if (mem.count > 1 && tok[k].front() != '{') {
        std::string joined = "{";
        for (size_t j = 0; j < mem.count && k < tok.size(); ++j, ++k)
          joined += (j ? " " : "") + tok[k];
        row.cells.push_back(joined + "}");
      } else {
        row.cells.push_back(tok[k++]);
      }
    }
    if (row.cells.size() != layout->second.size() || k != tok.size())
      throw InputError(origin, number,
                       table.name + " row: expected " + std::to_string(layout->second.size()) +
                           " values as declared by the typedef on line " +
                           std::to_string(table.line) + ", got " + std::to_string(tok.size() - 1) +
                           " tokens");
    table.rows.push_back(std::move(row));
  }
  if (!inside.empty())
    throw InputError(origin, inside_from,
                     "typedef " + inside + " is never closed (no '} NAME;' line)");
  return file;
}

}  // namespace fibertwin
