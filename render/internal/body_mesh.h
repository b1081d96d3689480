// The surfaces of the models' 3-D bodies as triangles, for the perspective view (`render
// --bodies`): the same hulls and cylinders the twin collides.
#pragma once

// Private to render/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_RENDER
#error "render/internal/ is private to render/ and its tests: include a public header"
#endif

#include <vector>

#include "models/bodies.h"

namespace fibertwin::render::internal {

struct MeshVertex {
  float x, y, z;     ///< in the shape's link frame, mm
  float nx, ny, nz;  ///< the face's (a hull) or the surface's (a cylinder) outward normal
};

/// Three vertices per triangle, counter-clockwise seen from outside. A hull's faces are found
/// from its points (each plane with every point on one side, its points fanned in order); a
/// cylinder is a prism of `segments` sides.
std::vector<MeshVertex> shape_triangles(const BodyShape& shape, int segments = 16);

}  // namespace fibertwin::render::internal
