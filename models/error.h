// Errors that fibertwin reports to its users.
#pragma once

#include <stdexcept>
#include <string>

namespace fibertwin {

/// Exit codes of the `fibertwin` command, documented in the README.
enum class ExitCode : int {
  kOk = 0,
  kCollision = 1,     ///< a checker found a collision or a limit violation
  kUsage = 2,         ///< bad command line
  kBadInput = 3,      ///< a file could not be read or parsed
  kInvalidScene = 4,  ///< readable input that cannot be planned (start collides, ...)
  kInternal = 5,      ///< an always-on invariant failed (NaN, clearance below the hard limit)
  kTooLarge = 6,      ///< an input file or one of its lines is over the size cap
};

/// Bad user input: carries `file:line: message` so the user knows what to change.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, long line, const std::string& message,
             ExitCode code = ExitCode::kBadInput);
  explicit InputError(const std::string& message, ExitCode code = ExitCode::kBadInput);
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

/// An always-on invariant that protects hardware failed; never caught to carry on.
class InternalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws InternalError with `what` when `condition` is false, in every build type.
#define FIBERTWIN_DEMAND(condition, what)                     \
  do {                                                        \
    if (!(condition)) throw ::fibertwin::InternalError(what); \
  } while (0)

}  // namespace fibertwin
