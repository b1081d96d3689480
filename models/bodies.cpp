#include "models/bodies.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/envelope.h"
#include "models/model.h"

namespace fibertwin {

const char* body_frame_name(BodyFrame frame) {
  return frame == BodyFrame::kBase ? "base" : frame == BodyFrame::kAlpha ? "alpha" : "beta";
}

std::vector<Eigen::Vector3d> shape_points(const BodyShape& shape, int rim_points,
                                          double* rim_error_mm) {
  if (rim_error_mm) *rim_error_mm = 0;
  if (shape.kind == BodyShape::Kind::kHull) return shape.points;
  std::vector<Eigen::Vector3d> out;
  const int n = std::max(rim_points, 3);
  out.reserve(2 * static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    const Eigen::Vector2d p =
        shape.center + shape.radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    out.emplace_back(p.x(), p.y(), shape.z_min);
    out.emplace_back(p.x(), p.y(), shape.z_max);
  }
  // Every rim point lies within half a chord of a sample.
  if (rim_error_mm) *rim_error_mm = shape.radius * std::sin(std::numbers::pi / n);
  return out;
}

namespace {

// The base zone: how far beyond half a pitch any point comes from the alpha axis, whatever the
// joints (a beta-frame point is at most the alpha arm's length further out).
double base_excess(const Model& model, const BodyLink& link,
                   const std::vector<Eigen::Vector3d>& pts, double rim) {
  double reach = 0;
  for (const auto& p : pts) {
    const double r = p.head<2>().norm() + rim;
    reach = std::max(reach, link.frame == BodyFrame::kBeta ? model.alpha_length_mm + r : r);
  }
  return reach - model.pitch_mm / 2;
}

// The widest stretch of [z_lo, z_hi] that none of the bands covers (0: none).
double band_gap(const std::vector<const EnvelopeLayer*>& bands, double z_lo, double z_hi) {
  std::vector<std::pair<double, double>> spans;
  for (const EnvelopeLayer* l : bands) spans.emplace_back(l->z_min_mm, l->z_max_mm);
  std::sort(spans.begin(), spans.end());
  double gap = 0, covered = z_lo;
  for (const auto& [lo, hi] : spans) {
    if (lo > covered) gap = std::max(gap, std::min(lo, z_hi) - covered);
    covered = std::max(covered, hi);
  }
  return std::max(gap, z_hi - covered);
}

// How far a beta-frame shape's furthest point lies outside the capsule of any of the bands.
double capsule_excess(const std::vector<const EnvelopeLayer*>& bands,
                      const std::vector<Eigen::Vector3d>& pts, double rim) {
  double excess = -1e300;
  for (const EnvelopeLayer* l : bands)
    for (const auto& p : pts) {
      const Vec2 q(p.x(), p.y());
      const double d = segment_distance(q, q, Vec2(l->s0_mm, 0), Vec2(l->s1_mm, 0));
      excess = std::max(excess, d + rim - l->radius_mm);
    }
  return excess;
}

// How far a shape that reaches no band lies from the nearest one, above or between them.
double outside_bands(const Model& model, double z_lo, double z_hi, double lowest_band) {
  double excess = z_lo - lowest_band;
  for (const EnvelopeLayer& l : model.layers) {
    if (z_lo > l.z_max_mm) excess = std::min(excess, z_lo - l.z_max_mm);
    if (z_hi < l.z_min_mm) excess = std::min(excess, l.z_min_mm - z_hi);
  }
  return excess;
}

}  // namespace

std::vector<ShapeCover> body_cover(const Model& model) {
  std::vector<ShapeCover> out;
  double lowest_band = 1e300;
  for (const EnvelopeLayer& l : model.layers) lowest_band = std::min(lowest_band, l.z_min_mm);
  for (size_t li = 0; li < model.bodies.size(); ++li) {
    const BodyLink& link = model.bodies[li];
    for (size_t si = 0; si < link.shapes.size(); ++si) {
      double rim = 0;
      const std::vector<Eigen::Vector3d> pts = shape_points(link.shapes[si], 720, &rim);
      double z_lo = 1e300, z_hi = -1e300;
      for (const auto& p : pts) z_lo = std::min(z_lo, p.z()), z_hi = std::max(z_hi, p.z());
      ShapeCover c{li, si, "", 0};
      // The bands it reaches; it must lie inside each of their capsules, so that wherever two
      // units' shapes meet, both are inside one layer's capsule there.
      std::vector<const EnvelopeLayer*> bands;
      for (const EnvelopeLayer& l : model.layers)
        if (z_hi >= l.z_min_mm && z_lo <= l.z_max_mm) bands.push_back(&l);
      if (bands.empty() && z_hi <= lowest_band) {
        c.zone = "base";
        c.excess_mm = base_excess(model, link, pts, rim);
      } else if (bands.empty()) {
        c.excess_mm = outside_bands(model, z_lo, z_hi, lowest_band);
      } else if (const double gap = band_gap(bands, z_lo, z_hi); gap > 0) {
        c.excess_mm = gap;  // a part at heights no band covers
      } else if (link.frame != BodyFrame::kBeta) {
        // A base or alpha part reaching a layer's band: where it lies against the beta arm's
        // capsules depends on the beta angle, so no zone contains it.
        c.excess_mm = z_hi - lowest_band;
      } else {
        c.excess_mm = capsule_excess(bands, pts, rim);
        for (const EnvelopeLayer* l : bands) c.zone += (c.zone.empty() ? "" : "+") + l->name;
      }
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace fibertwin
