// An RGB image in memory (row 0 at the top) and its PNG encoding: what the renderer hands back
// and what every output (PNG frames, stills, the HTML report, the video encoder) consumes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fibertwin::render {

/// 8-bit RGB colour.
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< width * height * 3 bytes, row 0 at the top

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
  Rgb at(int x, int y) const {
    const size_t k = (static_cast<size_t>(y) * width + x) * 3;
    return {rgb[k], rgb[k + 1], rgb[k + 2]};
  }
  void set(int x, int y, Rgb c) {
    const size_t k = (static_cast<size_t>(y) * width + x) * 3;
    rgb[k] = c.r, rgb[k + 1] = c.g, rgb[k + 2] = c.b;
  }
};

/// The PNG file's bytes (8-bit RGB, no interlace).
std::string encode_png(const Image& image);

/// Writes the image as PNG, atomically. Throws InputError naming `path`.
void write_png(const std::string& path, const Image& image);

/// Reads an 8-bit RGB or RGBA PNG (alpha dropped), for tests and tools. Throws InputError.
Image read_png(const std::string& path);

}  // namespace fibertwin::render
