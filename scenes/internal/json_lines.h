// What the JSON readers of scenes/ (waveforms, point lists, move tables) share: the text parsed
// with the file named on an error, a file told by its "format" field, and where in the text an
// object of the root's one array of objects begins, the line a reader's message names for a
// field of that object (nlohmann-json keeps no positions).
#pragma once

// Private to scenes/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_SCENES
#error "scenes/internal/ is private to scenes/ and its tests: include a public header"
#endif

#include <cstddef>
#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/input_file.h"

namespace fibertwin {

/// `text`, read from `path`, parsed; InputError naming the file when it is not JSON.
inline nlohmann::json parse_json_text(const std::string& text, const std::string& path) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, std::string("not valid JSON: ") + e.what());
  }
}

/// Is `path` a JSON object whose "format" field is `format`? False for anything else, a file
/// that cannot be read included.
inline bool json_file_has_format(const std::string& path, const char* format) {
  try {
    const nlohmann::json root = nlohmann::json::parse(read_input_file(path));
    return root.is_object() && root.contains("format") && root["format"] == format;
  } catch (const std::exception&) {
    return false;
  }
}

/// The line of the `index`-th object at depth 2 (the objects of an array at the root); 0 when
/// there is no such object.
inline long array_object_line(const std::string& text, size_t index) {
  long line = 1;
  int depth = 0;
  size_t seen = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (c == '\n') ++line;
    if (in_string) {
      escaped = !escaped && c == '\\';
      if (c == '"' && !escaped) in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '{' && depth == 2 && seen++ == index) return line;
    if (c == '{' || c == '[') ++depth;
    if (c == '}' || c == ']') --depth;
  }
  return 0;
}

}  // namespace fibertwin
