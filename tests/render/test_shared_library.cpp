// The libraries rendering opens at run time: a missing one is a clear error, not a crash.
#include <gtest/gtest.h>

#include <string>

#include "models/error.h"
#include "render/internal/shared_library.h"

namespace fibertwin::render::internal {
namespace {

std::string message_of_opening(const char* soname) {
  try {
    SharedLibrary lib(soname, "libnothing1");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SharedLibrary, AMissingLibraryNamesItselfAndThePackageToInstall) {
  const std::string m = message_of_opening("libfibertwin-no-such-library.so.1");
  EXPECT_NE(m.find("libfibertwin-no-such-library.so.1"), std::string::npos) << m;
  EXPECT_NE(m.find("install the Debian package libnothing1"), std::string::npos) << m;
}

TEST(SharedLibrary, AMissingFunctionIsNamed) {
  const SharedLibrary libc("libc.so.6", "libc6");
  int (*f)(int) = nullptr;
  try {
    libc.bind(f, "fibertwin_no_such_function");
    FAIL() << "bound a function libc does not have";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fibertwin_no_such_function"), std::string::npos);
  }
  libc.bind(f, "abs");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f(-3), 3);
}

}  // namespace
}  // namespace fibertwin::render::internal
