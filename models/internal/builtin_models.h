// The model JSON files of models/builtin/, compiled into the binary by CMake.
#pragma once

// Private to models/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_MODELS
#error "models/internal/ is private to models/ and its tests: include a public header"
#endif

#include <string>
#include <vector>

namespace fibertwin {

struct BuiltinModel {
  std::string name;
  std::string json;
};

const std::vector<BuiltinModel>& builtin_models();

}  // namespace fibertwin
