#include "render/internal/body_mesh.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace fibertwin::render::internal {

namespace {

void add(std::vector<MeshVertex>& out, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                 static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())});
}

std::vector<MeshVertex> cylinder(const BodyShape& s, int segments) {
  std::vector<MeshVertex> out;
  const double step = 2 * std::numbers::pi / segments;
  const Eigen::Vector3d up(0, 0, 1);
  for (int k = 0; k < segments; ++k) {
    const double a0 = k * step, a1 = (k + 1) * step;
    const Eigen::Vector3d n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3d c(s.center.x(), s.center.y(), 0);
    const Eigen::Vector3d b0 = c + s.radius * n0 + s.z_min * up,
                          b1 = c + s.radius * n1 + s.z_min * up;
    const Eigen::Vector3d t0 = c + s.radius * n0 + s.z_max * up,
                          t1 = c + s.radius * n1 + s.z_max * up;
    add(out, b0, n0), add(out, b1, n1), add(out, t1, n1);
    add(out, b0, n0), add(out, t1, n1), add(out, t0, n0);
    add(out, c + s.z_max * up, up), add(out, t0, up), add(out, t1, up);
    add(out, c + s.z_min * up, -up), add(out, b1, -up), add(out, b0, -up);
  }
  return out;
}

std::vector<MeshVertex> hull(const BodyShape& s) {
  const std::vector<Eigen::Vector3d>& p = s.points;
  double size = 0;
  for (const auto& a : p) size = std::max(size, (a - p[0]).norm());
  const double eps = 1e-9 * std::max(size, 1.0);
  std::vector<std::pair<Eigen::Vector3d, double>> planes;  // outward normal, offset
  std::vector<MeshVertex> out;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j)
      for (size_t k = j + 1; k < p.size(); ++k) {
        Eigen::Vector3d n = (p[j] - p[i]).cross(p[k] - p[i]);
        if (n.norm() <= eps * size) continue;
        n.normalize();
        double d = n.dot(p[i]);
        bool above = false, below = false;
        for (const auto& q : p) {
          const double h = n.dot(q) - d;
          above |= h > eps, below |= h < -eps;
        }
        if (above && below) continue;  // not a face
        if (above) n = -n, d = -d;
        const bool known = std::any_of(planes.begin(), planes.end(), [&](const auto& f) {
          return (f.first - n).norm() < 1e-9 && std::abs(f.second - d) < eps;
        });
        if (known) continue;
        planes.emplace_back(n, d);
        // The face's points in order about their centre, fanned from the first.
        std::vector<Eigen::Vector3d> face;
        for (const auto& q : p)
          if (std::abs(n.dot(q) - d) <= eps) face.push_back(q);
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (const auto& q : face) centre += q;
        centre /= static_cast<double>(face.size());
        const auto far =
            std::max_element(face.begin(), face.end(), [&](const auto& a, const auto& b) {
              return (a - centre).norm() < (b - centre).norm();
            });
        const Eigen::Vector3d u = (*far - centre).normalized(), v = n.cross(u);
        std::sort(face.begin(), face.end(), [&](const auto& a, const auto& b) {
          return std::atan2((a - centre).dot(v), (a - centre).dot(u)) <
                 std::atan2((b - centre).dot(v), (b - centre).dot(u));
        });
        for (size_t m = 1; m + 1 < face.size(); ++m)
          add(out, face[0], n), add(out, face[m], n), add(out, face[m + 1], n);
      }
  return out;
}

}  // namespace

std::vector<MeshVertex> shape_triangles(const BodyShape& shape, int segments) {
  return shape.kind == BodyShape::Kind::kCylinder ? cylinder(shape, std::max(3, segments))
                                                  : hull(shape);
}

}  // namespace fibertwin::render::internal
