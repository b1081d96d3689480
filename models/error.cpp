#include "models/error.h"

namespace fibertwin {

namespace {
std::string located(const std::string& file, long line, const std::string& message) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on chained operator+.
  std::string out;
  out.append(file);
  if (line > 0) {
    out.push_back(':');
    out.append(std::to_string(line));
  }
  out.append(": ");
  out.append(message);
  return out;
}
}  // namespace

InputError::InputError(const std::string& file, long line, const std::string& message,
                       ExitCode code)
    : std::runtime_error(located(file, line, message)), code_(code) {}

InputError::InputError(const std::string& message, ExitCode code)
    : std::runtime_error(message), code_(code) {}

}  // namespace fibertwin
