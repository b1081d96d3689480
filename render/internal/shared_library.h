// A system library opened when first needed instead of linked (render/CMakeLists.txt says why).
#pragma once

// Private to render/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_RENDER
#error "render/internal/ is private to render/ and its tests: include a public header"
#endif

#include <string>

namespace fibertwin::render::internal {

/// A library opened by its soname and kept open for the life of the process (its functions are
/// held in process-wide pointers). Throws InputError naming the library and the Debian package
/// to install when it cannot be opened, or the function it lacks.
class SharedLibrary {
 public:
  SharedLibrary(const char* soname, const char* debian_package);

  /// Sets `function` to the library's function `name`.
  template <class F>
  void bind(F& function, const char* name) const {
    function = reinterpret_cast<F>(symbol(name));
  }

 private:
  void* symbol(const char* name) const;

  void* handle_ = nullptr;
  std::string soname_, package_;
};

}  // namespace fibertwin::render::internal
