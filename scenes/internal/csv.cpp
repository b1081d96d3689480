#include "scenes/internal/csv.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "models/error.h"
#include "models/input_file.h"

namespace fibertwin::csv {

namespace {
std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}
}  // namespace

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    size_t pos = line.find(separator, start);
    cells.push_back(
        trim(line.substr(start, pos == std::string::npos ? std::string::npos : pos - start)));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  return cells;
}

std::vector<std::string> split_whitespace(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  std::string cell;
  while (in >> cell) cells.push_back(cell);
  return cells;
}

bool parse_double(const std::string& cell, double* out) {
  if (cell.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

Table Table::read(const std::string& path) {
  return parse(read_input_file(path), path);
}

Table Table::parse(const std::string& text, const std::string& origin) {
  Table t;
  t.origin_ = origin;
  if (text.size() > kMaxInputBytes)
    throw InputError(origin, 0, "file too large", ExitCode::kTooLarge);
  if (const size_t nul = text.find('\0'); nul != std::string::npos)
    throw InputError(origin,
                     1 + static_cast<long>(
                             std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n')),
                     "binary data (a NUL byte), not a CSV text file");
  check_line_lengths(text, origin);
  std::istringstream in(text);
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string trimmed = trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    std::vector<std::string> cells = split(line, ',');
    if (t.header_.empty()) {
      t.header_ = cells;
      t.header_line_ = number;
      for (size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].empty()) throw InputError(origin, number, "empty column name in the header");
        for (size_t j = 0; j < i; ++j)
          if (cells[j] == cells[i])
            throw InputError(origin, number, "duplicate column '" + cells[i] + "'");
      }
      continue;
    }
    if (cells.size() != t.header_.size())
      throw InputError(origin, number,
                       "expected " + std::to_string(t.header_.size()) +
                           " cells as in the header, got " + std::to_string(cells.size()));
    t.rows_.push_back({number, std::move(cells)});
  }
  if (t.header_.empty()) throw InputError(origin, 0, "empty file: no header line");
  return t;
}

int Table::column(const std::string& name, bool required) const {
  for (size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return static_cast<int>(i);
  if (required) throw InputError(origin_, header_line_, "missing column '" + name + "'");
  return -1;
}

double Table::number(const Row& row, int col) const {
  double v = 0;
  if (!parse_double(row.cells[col], &v))
    throw InputError(
        origin_, row.line,
        "column '" + header_[col] + "': expected a finite number, got '" + row.cells[col] + "'");
  return v;
}

long Table::integer(const Row& row, int col) const {
  const std::string& cell = row.cells[col];
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(cell.c_str(), &end, 10);
  if (cell.empty() || end != cell.c_str() + cell.size() || errno == ERANGE)
    throw InputError(origin_, row.line,
                     "column '" + header_[col] + "': expected an integer, got '" + cell + "'");
  return v;
}

}  // namespace fibertwin::csv
