// A built-in 5x7 bitmap font for the overlay: no font files, no display. Internal to render/.
#pragma once

// Private to render/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_RENDER
#error "render/internal/ is private to render/ and its tests: include a public header"
#endif

#include <string>

#include "render/image.h"

namespace fibertwin::render::internal {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

/// Draws `text` with its top-left corner at (x, y), each font pixel `scale` pixels wide.
/// Lower case is drawn as upper case; characters without a glyph as a box.
void draw_text(Image& image, int x, int y, const std::string& text, int scale, Rgb colour);

/// Width in pixels of `text` drawn at `scale`.
int text_width(const std::string& text, int scale);

/// Darkens the rectangle (for legible text over the scene).
void shade_rect(Image& image, int x, int y, int w, int h, double keep);

/// Fills the rectangle with a colour.
void fill_rect(Image& image, int x, int y, int w, int h, Rgb colour);

}  // namespace fibertwin::render::internal
