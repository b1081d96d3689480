// The model JSON files of models/builtin/, compiled into the binary by CMake.
#pragma once

#include <string>
#include <vector>

namespace fibertwin {

struct BuiltinModel {
  std::string name;
  std::string json;
};

const std::vector<BuiltinModel>& builtin_models();

}  // namespace fibertwin
