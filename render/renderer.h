// Offscreen rendering of a scene with OSMesa (software OpenGL 4.5 core, no display, no GPU):
// instanced capsule prisms for the bases, arms, fibers and targets, a depth buffer,
// supersampled anti-aliasing, and an overlay drawn with a built-in bitmap font.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/state.h"
#include "scenes/scene.h"

namespace fibertwin::render {

enum class ViewKind { kTop, kPerspective };

struct ViewOptions {
  int width = 1280, height = 720;  ///< output size in pixels
  ViewKind kind = ViewKind::kTop;
  bool has_region = false;  ///< false: the whole focal plane
  double region_x_mm = 0, region_y_mm = 0, region_r_mm = 0;
  std::vector<int> highlight;  ///< positioner ids drawn with a ring around the base
  int supersample = 2;         ///< render at this multiple of the size and filter down
  int msaa = 1;                ///< multisample anti-aliasing samples (1 = none; slower than
                               ///< supersampling on llvmpipe)
  bool overlay = true;         ///< time, counts and scene name
  /// The perspective view draws the arms as the model's 3-D bodies (Model::bodies) instead of
  /// the envelope's capsules; the top view does not (InputError, usage).
  bool bodies = false;
};

/// The colours of the states and parts, so that tests and legends agree with the frames.
/// Flat faces seen from the top view get exactly these colours.
Rgb status_colour(Status s);
Rgb fiber_colour();
Rgb target_colour();
Rgb highlight_colour();
Rgb obstacle_colour();  ///< a fixed obstacle (fiducial), flat from the top
Rgb background_colour();

/// Parses "top" or "perspective"; throws InputError (usage) otherwise.
ViewKind parse_view(const std::string& text);

/// An OSMesa context and the GL objects for one scene and output size. Not thread-safe; one
/// renderer per thread. Construction throws InternalError when OSMesa cannot give a 4.5 core
/// context.
class Renderer {
 public:
  Renderer(const Scene& scene, const ViewOptions& view);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws one instant.
  Image render(const Snapshot& snapshot);

  /// The pixel (column, row from the top) where the focal-plane point (x, y, z) appears.
  /// For tests and for placing labels.
  void project(double x_mm, double y_mm, double z_mm, double& column, double& row) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fibertwin::render
