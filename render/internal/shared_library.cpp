#include "render/internal/shared_library.h"

#include <dlfcn.h>

#include "models/error.h"

namespace fibertwin::render::internal {

namespace {
std::string last_dl_error() {
  const char* e = dlerror();
  return e ? e : "unknown error";
}
}  // namespace

SharedLibrary::SharedLibrary(const char* soname, const char* debian_package)
    : soname_(soname), package_(debian_package) {
  // RTLD_LOCAL: its symbols stay its own; only the pointers bound here reach them.
  handle_ = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
  if (!handle_)
    throw InputError(soname_, 0,
                     "cannot open the library rendering needs (install the Debian package " +
                         package_ + "): " + last_dl_error());
}

void* SharedLibrary::symbol(const char* name) const {
  dlerror();
  void* f = dlsym(handle_, name);
  if (!f)
    throw InputError(soname_, 0,
                     std::string("has no function ") + name + " (" + package_ +
                         " of another version than fibertwin was built with?): " + last_dl_error());
  return f;
}

}  // namespace fibertwin::render::internal
