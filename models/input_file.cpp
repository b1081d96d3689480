#include "models/input_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "models/error.h"

namespace fibertwin {

namespace {

std::string size_text(std::uintmax_t bytes) {
  return bytes >= (std::uintmax_t{1} << 20) ? std::to_string(bytes >> 20) + " MiB"
                                            : std::to_string(bytes) + " bytes";
}

}  // namespace

void check_input_file(const std::string& path, std::size_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path, 0, "cannot open the file (does it exist?)");
  // Only regular files: a FIFO or /dev/zero would block or never end.
  if (!fs::is_regular_file(status))
    throw InputError(path, 0, "not a regular file (a directory or a device?): give a file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, 0, "cannot read the file size");
  if (size > max_bytes)
    throw InputError(path, 0,
                     "file too large: " + size_text(size) + ", the limit is " +
                         size_text(max_bytes) + " (is this the right file?)",
                     ExitCode::kTooLarge);
}

std::string read_input_bytes(const std::string& path, std::size_t max_bytes) {
  check_input_file(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the file (permissions?)");
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  if (s.size() > max_bytes)  // the file grew while we read it
    throw InputError(path, 0, "file too large", ExitCode::kTooLarge);
  return s;
}

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  std::string s = read_input_bytes(path, max_bytes);
  if (const size_t nul = s.find('\0'); nul != std::string::npos) {
    const long line =
        1 + static_cast<long>(std::count(s.begin(), s.begin() + static_cast<long>(nul), '\n'));
    throw InputError(path, line, "binary data (a NUL byte), not a text file");
  }
  // Spreadsheets and Windows editors start UTF-8 files with a byte-order mark; it is not text.
  if (s.starts_with("\xEF\xBB\xBF")) s.erase(0, 3);
  return s;
}

void check_line_lengths(const std::string& text, const std::string& origin, std::size_t max_line) {
  size_t start = 0;
  long line = 1;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end - start > max_line)
      throw InputError(origin, line,
                       "line too long: " + std::to_string(end - start) + " bytes, the limit is " +
                           std::to_string(max_line) + " (binary data or a missing line break?)",
                       ExitCode::kTooLarge);
    start = end + 1;
    ++line;
  }
}

}  // namespace fibertwin
