// Where in a JSON text an object of the root's one array of objects begins: the line a reader's
// message names for a field of that object (nlohmann-json keeps no positions).
#pragma once

// Private to scenes/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_SCENES
#error "scenes/internal/ is private to scenes/ and its tests: include a public header"
#endif

#include <cstddef>
#include <string>

namespace fibertwin {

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
