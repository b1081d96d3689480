#include "models/bodies.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/envelope.h"
#include "models/error.h"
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

// A shape's points at heights [lo, hi]: its own points there and where the segments between its
// points cross the two planes, whose hull is the shape clipped to the slab (a convex shape: every
// vertex of the clipped hull is a vertex or lies on a segment between two). A cylinder has the
// same footprint at every height: its rims are only brought into the slab.
std::vector<Eigen::Vector3d> slab_points(const BodyShape& shape,
                                         const std::vector<Eigen::Vector3d>& pts, double lo,
                                         double hi) {
  std::vector<Eigen::Vector3d> out;
  if (shape.kind == BodyShape::Kind::kCylinder) {
    for (Eigen::Vector3d p : pts) p.z() = std::clamp(p.z(), lo, hi), out.push_back(p);
    return out;
  }
  for (const auto& p : pts)
    if (p.z() >= lo && p.z() <= hi) out.push_back(p);
  for (size_t a = 0; a < pts.size(); ++a)
    for (size_t b = a + 1; b < pts.size(); ++b)
      for (const double z : {lo, hi}) {
        const double za = pts[a].z(), zb = pts[b].z();
        if ((za - z) * (zb - z) >= 0) continue;
        out.push_back(pts[a] + (z - za) / (zb - za) * (pts[b] - pts[a]));
      }
  return out;
}

// How far the furthest of `pts` lies outside the layer's capsule.
double capsule_excess(const EnvelopeLayer& l, const std::vector<Eigen::Vector3d>& pts, double rim) {
  double excess = -1e300;
  for (const auto& p : pts) {
    const Vec2 q(p.x(), p.y());
    const double d = segment_distance(q, q, Vec2(l.s0_mm, 0), Vec2(l.s1_mm, 0));
    excess = std::max(excess, d + rim - l.radius_mm);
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

struct Span {
  size_t link = 0, index = 0;  // into Model::bodies and its shapes
  const BodyShape* shape = nullptr;
  bool beta = false;
  std::vector<Eigen::Vector3d> pts;
  double rim = 0, z_lo = 0, z_hi = 0;
  // Does it have height inside the band, not only touch one of its planes?
  bool within(const EnvelopeLayer& l) const { return z_hi > l.z_min_mm && z_lo < l.z_max_mm; }
  bool touches(double z) const { return z == z_lo || z == z_hi; }
};

// Every shape of the model's bodies with its points (cylinders' rims sampled) and heights.
std::vector<Span> shape_spans(const Model& model) {
  std::vector<Span> spans;
  for (size_t li = 0; li < model.bodies.size(); ++li) {
    const BodyLink& link = model.bodies[li];
    for (size_t si = 0; si < link.shapes.size(); ++si) {
      Span s;
      s.link = li, s.index = si;
      s.shape = &link.shapes[si];
      s.beta = link.frame == BodyFrame::kBeta;
      s.pts = shape_points(link.shapes[si], 720, &s.rim);
      s.z_lo = 1e300, s.z_hi = -1e300;
      for (const auto& p : s.pts)
        s.z_lo = std::min(s.z_lo, p.z()), s.z_hi = std::max(s.z_hi, p.z());
      spans.push_back(std::move(s));
    }
  }
  return spans;
}

// How far the span's section at plane z lies outside the layer's capsule (a part that does not
// turn with the beta arm cannot be placed in a capsule: its height above the lowest band).
double section_excess(const Span& s, const EnvelopeLayer& l, double z, double lowest_band) {
  if (!s.beta) return s.z_hi - lowest_band;
  return capsule_excess(l, slab_points(*s.shape, s.pts, z, z), s.rim);
}

// Where two bands meet at a plane, the plane must belong to one of them: every part there,
// whichever band it comes from, inside that band's capsule (so two units' parts that meet there
// are inside one layer's capsules). The owner is the first band for which that holds, else the
// one with the least excess; the plane of a single band is that band's.
std::vector<std::pair<double, const EnvelopeLayer*>> plane_owners(const Model& model,
                                                                  const std::vector<Span>& spans,
                                                                  double lowest_band) {
  std::vector<double> planes;
  for (const EnvelopeLayer& l : model.layers)
    planes.push_back(l.z_min_mm), planes.push_back(l.z_max_mm);
  std::sort(planes.begin(), planes.end());
  planes.erase(std::unique(planes.begin(), planes.end()), planes.end());
  std::vector<std::pair<double, const EnvelopeLayer*>> owners;
  for (const double z : planes) {
    const EnvelopeLayer* best = nullptr;
    double best_excess = 1e300;
    for (const EnvelopeLayer& l : model.layers) {
      if (z < l.z_min_mm || z > l.z_max_mm) continue;
      double worst = -1e300;
      for (const Span& s : spans)
        if (s.touches(z) && !s.within(l))
          worst = std::max(worst, section_excess(s, l, z, lowest_band));
      if (worst < best_excess) best = &l, best_excess = worst;
      if (worst <= 0) break;
    }
    owners.emplace_back(z, best);
  }
  return owners;
}

}  // namespace

std::vector<ShapeCover> body_cover(const Model& model) {
  std::vector<ShapeCover> out;
  double lowest_band = 1e300;
  for (const EnvelopeLayer& l : model.layers) lowest_band = std::min(lowest_band, l.z_min_mm);
  const std::vector<Span> spans = shape_spans(model);
  const auto owners = plane_owners(model, spans, lowest_band);
  for (size_t k = 0; k < spans.size(); ++k) {
    const Span& s = spans[k];
    ShapeCover c{s.link, s.index, "", 0};
    // The bands it has height in, and the owners of the planes it ends on from outside them: it
    // must lie inside each one's capsule there, so that wherever two units' parts meet, both are
    // inside one layer's capsule.
    std::vector<const EnvelopeLayer*> bands;
    for (const EnvelopeLayer& l : model.layers)
      if (s.within(l)) bands.push_back(&l);
    std::vector<std::pair<double, const EnvelopeLayer*>> ends;
    for (const auto& [z, owner] : owners)
      if (s.touches(z) && !s.within(*owner)) ends.emplace_back(z, owner);
    if (bands.empty() && ends.empty() && s.z_hi < lowest_band) {
      c.zone = "base";
      c.excess_mm = base_excess(model, model.bodies[c.link], s.pts, s.rim);
    } else if (bands.empty() && ends.empty()) {
      c.excess_mm = outside_bands(model, s.z_lo, s.z_hi, lowest_band);
    } else if (const double gap = band_gap(bands, s.z_lo, s.z_hi); gap > 0 && s.z_hi > s.z_lo) {
      c.excess_mm = gap;  // a part at heights no band covers
    } else if (!s.beta) {
      // A base or alpha part reaching a layer's band: where it lies against the beta arm's
      // capsules depends on the beta angle, so no zone contains it.
      c.excess_mm = s.z_hi - lowest_band;
    } else {
      c.excess_mm = -1e300;
      std::vector<const EnvelopeLayer*> named;
      const auto name = [&](const EnvelopeLayer& l) {
        if (std::find(named.begin(), named.end(), &l) != named.end()) return;
        named.push_back(&l);
        c.zone += (c.zone.empty() ? "" : "+") + l.name;
      };
      for (const EnvelopeLayer* l : bands) {
        const double lo = std::max(s.z_lo, l->z_min_mm), hi = std::min(s.z_hi, l->z_max_mm);
        c.excess_mm =
            std::max(c.excess_mm, capsule_excess(*l, slab_points(*s.shape, s.pts, lo, hi), s.rim));
        name(*l);
      }
      for (const auto& [z, owner] : ends) {
        c.excess_mm = std::max(c.excess_mm, section_excess(s, *owner, z, lowest_band));
        name(*owner);
      }
    }
    out.push_back(c);
  }
  return out;
}

std::vector<std::string> bodies_outside_envelope(const Model& model) {
  std::vector<std::string> out;
  for (const ShapeCover& c : body_cover(model))
    if (!c.contained())
      out.push_back(model.bodies[c.link].name + " shape " + std::to_string(c.shape));
  return out;
}

Model with_body_layers(const Model& model, double margin_mm) {
  if (model.bodies.empty())
    throw InputError(model.name + ": --guard-bodies: the model states no bodies", ExitCode::kUsage);
  Model out = model;
  const std::vector<Span> spans = shape_spans(model);
  std::vector<std::pair<double, double>> bands;
  for (const EnvelopeLayer& l : model.layers) bands.emplace_back(l.z_min_mm, l.z_max_mm);
  std::sort(bands.begin(), bands.end());
  for (size_t k = 0; k + 1 < bands.size(); ++k) {
    const double g0 = bands[k].second, g1 = bands[k + 1].first;
    bands[k + 1].second = std::max(bands[k + 1].second, bands[k].second);
    if (g1 <= g0) continue;
    // Every beta-frame part at the gap's heights, and the links they belong to.
    double x_lo = 1e300, x_hi = -1e300, half_width = 0;
    std::vector<std::string> links;
    for (const Span& s : spans) {
      if (!s.beta || s.z_hi <= g0 || s.z_lo >= g1) continue;
      for (const auto& p : slab_points(*s.shape, s.pts, g0, g1)) {
        x_lo = std::min(x_lo, p.x()), x_hi = std::max(x_hi, p.x());
        half_width = std::max(half_width, std::abs(p.y()) + s.rim);
      }
      const std::string& name = model.bodies[s.link].name;
      if (std::find(links.begin(), links.end(), name) == links.end()) links.push_back(name);
    }
    if (links.empty()) continue;
    // The capsule on [x_lo, x_hi] with the parts' half-width for radius holds each of them:
    // every point lies within it of the axis segment, by its own x.
    EnvelopeLayer l;
    for (const std::string& name : links) l.name += name + "_";
    char heights[64];
    std::snprintf(heights, sizeof heights, "z%g_%g", g0, g1);
    l.name += heights;
    l.s0_mm = x_lo, l.s1_mm = x_hi, l.radius_mm = half_width + margin_mm;
    l.z_min_mm = g0, l.z_max_mm = g1;
    out.layers.push_back(l);
  }
  for (const ShapeCover& c : body_cover(out))
    if (!c.contained())
      throw InputError(model.name + ": --guard-bodies: " + model.bodies[c.link].name + " shape " +
                           std::to_string(c.shape) + " lies " + std::to_string(c.excess_mm) +
                           " mm outside " + (c.zone.empty() ? "every band" : "zone " + c.zone) +
                           ", which no layer on the beta arm's gaps can hold",
                       ExitCode::kBadInput);
  return out;
}

}  // namespace fibertwin
