#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <unordered_set>

#include <Eigen/Geometry>

#include "models/envelope.h"
#include "models/error.h"
#include "models/units.h"
#include "render/internal/body_mesh.h"
#include "render/internal/font.h"
#include "render/internal/gl_context.h"

namespace fibertwin::render {

namespace {

using Mat4 = Eigen::Matrix4f;
using Vec3f = Eigen::Vector3f;

// One capsule prism: the 2D capsule from a to b with `radius`, extruded from z0 to z1.
// Discs are capsules with a == b. `lit` 0 gives the flat colour whatever the view.
struct Instance {
  float ax, ay, bx, by;
  float radius, z0, z1, unused;
  float r, g, b, lit;
};
static_assert(sizeof(Instance) == 12 * sizeof(float));

constexpr int kArcSegments = 8;  // per half circle: a capsule outline has 2 * (8 + 1) points

const char* kVertexShader = R"(#version 450 core
layout(location = 0) in vec4 shape;   // end (0 = a, 1 = b), angle, height (0 = z0, 1 = z1), cap
layout(location = 1) in vec4 ends;    // ax, ay, bx, by
layout(location = 2) in vec4 geom;    // radius, z0, z1, -
layout(location = 3) in vec4 colour;  // rgb, lit
uniform mat4 mvp;
uniform float z_scale;
out vec3 normal;
out vec3 base_colour;
flat out float lit;
void main() {
  vec2 a = ends.xy, b = ends.zw;
  vec2 d = b - a;
  float len = length(d);
  vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 perp = vec2(-dir.y, dir.x);
  vec2 outward = cos(shape.y) * dir + sin(shape.y) * perp;
  vec2 p = (shape.x < 0.5 ? a : b) + geom.x * outward;
  float z = mix(geom.y, geom.z, shape.z) * z_scale;
  gl_Position = mvp * vec4(p, z, 1.0);
  normal = shape.w > 0.5 ? vec3(0.0, 0.0, 1.0) : vec3(outward, 0.0);
  base_colour = colour.rgb;
  lit = colour.a;
}
)";

const char* kFragmentShader = R"(#version 450 core
in vec3 normal;
in vec3 base_colour;
flat in float lit;
uniform vec3 light;
uniform float ambient;
out vec4 frag;
void main() {
  float k = 1.0;
  if (lit > 0.5) k = ambient + (1.0 - ambient) * max(dot(normalize(normal), light), 0.0);
  frag = vec4(base_colour * k, 1.0);
}
)";

// The 3-D bodies: world-space triangles with a colour each, lit like the capsules.
const char* kMeshVertexShader = R"(#version 450 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 surface_normal;
layout(location = 2) in vec3 colour;
uniform mat4 mvp;
uniform float z_scale;
out vec3 normal;
out vec3 base_colour;
flat out float lit;
void main() {
  gl_Position = mvp * vec4(position.xy, position.z * z_scale, 1.0);
  normal = surface_normal;
  base_colour = colour;
  lit = 1.0;
}
)";

Rgb rgb(int r, int g, int b) {
  return {static_cast<uint8_t>(r), static_cast<uint8_t>(g), static_cast<uint8_t>(b)};
}

Mat4 look_at(const Vec3f& eye, const Vec3f& centre, const Vec3f& up) {
  const Vec3f f = (centre - eye).normalized();
  const Vec3f s = f.cross(up).normalized();
  const Vec3f u = s.cross(f);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Mat4 perspective(float fov_y, float aspect, float near, float far) {
  const float t = 1.0f / std::tan(fov_y / 2);
  Mat4 m = Mat4::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

}  // namespace

Rgb status_colour(Status s) {
  switch (s) {
    case Status::kIdle:
      return rgb(140, 140, 150);
    case Status::kMoving:
      return rgb(60, 130, 255);
    case Status::kConverged:
      return rgb(50, 200, 80);
    case Status::kStalled:
      return rgb(255, 160, 30);
    case Status::kDeadlocked:
      return rgb(230, 40, 40);
    case Status::kContact:
      return rgb(255, 50, 230);
  }
  return rgb(255, 255, 255);
}
Rgb fiber_colour() {
  return rgb(255, 255, 255);
}
Rgb target_colour() {
  return rgb(255, 230, 60);
}
Rgb highlight_colour() {
  return rgb(40, 230, 255);
}
Rgb obstacle_colour() {
  return rgb(205, 190, 170);
}
Rgb background_colour() {
  return rgb(18, 20, 28);
}

ViewKind parse_view(const std::string& text) {
  if (text == "top") return ViewKind::kTop;
  if (text == "perspective") return ViewKind::kPerspective;
  throw InputError("--view: expected top or perspective, got '" + text + "'", ExitCode::kUsage);
}

struct Renderer::Impl {
  const Scene& scene;
  ViewOptions view;
  int ss_width, ss_height;
  internal::GlContext context;
  GLuint program = 0, vao = 0, shape_vbo = 0, index_vbo = 0, instance_vbo = 0;
  GLuint mesh_program = 0, mesh_vao = 0, mesh_vbo = 0;
  // Per body link, its shapes' triangles in the link's frame; the frame's vertices this frame.
  std::vector<std::vector<internal::MeshVertex>> link_meshes;
  std::vector<float> mesh;  ///< x, y, z, nx, ny, nz, r, g, b per vertex
  GLuint ss_fbo = 0, ss_colour = 0, ss_depth = 0, out_fbo = 0, out_colour = 0;
  GLsizei cap_indices = 0, all_indices = 0;
  Mat4 mvp = Mat4::Identity();
  float z_scale = 1;
  double mm_per_pixel = 1;
  std::vector<Instance> instances;
  std::vector<uint8_t> readback;
  std::vector<char> highlighted;
  // Layer heights: the lowest and the highest envelope layer.
  const EnvelopeLayer* lower = nullptr;
  const EnvelopeLayer* upper = nullptr;
  double base_radius = 1, alpha_radius = 0.5;

  Impl(const Scene& s, const ViewOptions& v)
      : scene(s),
        view(v),
        ss_width(v.width * std::max(1, v.supersample)),
        ss_height(v.height * std::max(1, v.supersample)),
        context(v.width, v.height) {
    if (v.bodies && v.kind != ViewKind::kPerspective)
      throw InputError("render --bodies: the 3-D bodies are drawn in the perspective view",
                       ExitCode::kUsage);
    if (v.bodies && s.model.bodies.empty())
      throw InputError("render --bodies: the model '" + s.model.name + "' states no 3-D bodies",
                       ExitCode::kUsage);
    setup_geometry();
    if (v.bodies) setup_bodies();
    setup_framebuffers();
    setup_camera();
    std::unordered_set<int> ids(view.highlight.begin(), view.highlight.end());
    highlighted.resize(s.layout.positioners.size());
    for (size_t i = 0; i < highlighted.size(); ++i)
      highlighted[i] = ids.count(s.layout.positioners[i].id) > 0;
  }

  ~Impl() {
    glDeleteFramebuffers(1, &ss_fbo);
    glDeleteFramebuffers(1, &out_fbo);
    GLuint rbs[] = {ss_colour, ss_depth, out_colour};
    glDeleteRenderbuffers(3, rbs);
    GLuint buffers[] = {shape_vbo, index_vbo, instance_vbo, mesh_vbo};
    glDeleteBuffers(mesh_vbo ? 4 : 3, buffers);
    glDeleteVertexArrays(1, &vao);
    if (mesh_vao) glDeleteVertexArrays(1, &mesh_vao);
    glDeleteProgram(program);
    if (mesh_program) glDeleteProgram(mesh_program);
  }

  void setup_bodies() {
    mesh_program = internal::link_program(kMeshVertexShader, kFragmentShader);
    for (const BodyLink& link : scene.model.bodies) {
      link_meshes.emplace_back();
      for (const BodyShape& shape : link.shapes) {
        const std::vector<internal::MeshVertex> t = internal::shape_triangles(shape);
        link_meshes.back().insert(link_meshes.back().end(), t.begin(), t.end());
      }
    }
    glGenVertexArrays(1, &mesh_vao);
    glBindVertexArray(mesh_vao);
    glGenBuffers(1, &mesh_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo);
    for (GLuint a = 0; a < 3; ++a) {
      glEnableVertexAttribArray(a);
      glVertexAttribPointer(
          a, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float),
          reinterpret_cast<const void*>(static_cast<uintptr_t>(a * 3 * sizeof(float))));
    }
    glBindVertexArray(0);
  }

  // One unit's bodies at `pose` in the colour of its state: each link in its frame (the base's,
  // the alpha arm's from the base, the beta arm's from the elbow), alpha darker than beta.
  void add_bodies(const Arm& arm, const JointPose& pose, Rgb c, Rgb base_c) {
    const Vec2 elbow = elbow_position(arm, pose.alpha);
    for (size_t l = 0; l < link_meshes.size(); ++l) {
      const BodyLink& link = scene.model.bodies[l];
      double angle = arm.orient;
      Vec2 origin = arm.base;
      Rgb colour = base_c;
      if (link.frame == BodyFrame::kAlpha) angle += pose.alpha, colour = scaled(c, 0.55);
      if (link.frame == BodyFrame::kBeta) {
        angle += pose.alpha + pose.beta, origin = elbow;
        colour = link.name == "fiber_holder" ? c : scaled(c, 0.75);
      }
      const float cs = static_cast<float>(std::cos(angle)),
                  sn = static_cast<float>(std::sin(angle));
      const float ox = static_cast<float>(origin.x()), oy = static_cast<float>(origin.y());
      const float r = colour.r / 255.0f, g = colour.g / 255.0f, b = colour.b / 255.0f;
      for (const internal::MeshVertex& v : link_meshes[l])
        mesh.insert(mesh.end(), {ox + cs * v.x - sn * v.y, oy + sn * v.x + cs * v.y, v.z,
                                 cs * v.nx - sn * v.ny, sn * v.nx + cs * v.ny, v.nz, r, g, b});
    }
  }

  void setup_geometry() {
    program = internal::link_program(kVertexShader, kFragmentShader);
    // The capsule outline, counter-clockwise: half circle around b, then around a.
    std::vector<std::array<float, 2>> outline;
    const float pi = std::numbers::pi_v<float>;
    for (int k = 0; k <= kArcSegments; ++k)
      outline.push_back({1.0f, -pi / 2 + pi * static_cast<float>(k) / kArcSegments});
    for (int k = 0; k <= kArcSegments; ++k)
      outline.push_back({0.0f, pi / 2 + pi * static_cast<float>(k) / kArcSegments});
    const auto m = static_cast<GLushort>(outline.size());
    std::vector<float> shape;
    auto add = [&](const std::array<float, 2>& o, float height, float cap) {
      shape.insert(shape.end(), {o[0], o[1], height, cap});
    };
    for (const auto& o : outline) add(o, 1, 1);  // top cap: 0 .. m-1
    for (const auto& o : outline) add(o, 0, 0);  // side, bottom: m .. 2m-1
    for (const auto& o : outline) add(o, 1, 0);  // side, top: 2m .. 3m-1
    std::vector<GLushort> index;
    for (GLushort k = 1; k + 1 < m; ++k)
      index.insert(index.end(), {0, k, static_cast<GLushort>(k + 1)});
    cap_indices = static_cast<GLsizei>(index.size());
    for (GLushort k = 0; k < m; ++k) {
      const auto k1 = static_cast<GLushort>((k + 1) % m);
      const auto b0 = static_cast<GLushort>(m + k), b1 = static_cast<GLushort>(m + k1);
      const auto t0 = static_cast<GLushort>(2 * m + k), t1 = static_cast<GLushort>(2 * m + k1);
      index.insert(index.end(), {b0, b1, t1, b0, t1, t0});
    }
    all_indices = static_cast<GLsizei>(index.size());

    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &shape_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, shape_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(shape.size() * sizeof(float)),
                 shape.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    glGenBuffers(1, &index_vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_vbo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(index.size() * sizeof(GLushort)),
                 index.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &instance_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, instance_vbo);
    for (GLuint a = 1; a <= 3; ++a) {
      glEnableVertexAttribArray(a);
      glVertexAttribPointer(
          a, 4, GL_FLOAT, GL_FALSE, sizeof(Instance),
          reinterpret_cast<const void*>(static_cast<uintptr_t>((a - 1) * 4 * sizeof(float))));
      glVertexAttribDivisor(a, 1);
    }
  }

  void setup_framebuffers() {
    auto renderbuffer = [](GLenum format, int w, int h, int samples) {
      GLuint rb = 0;
      glGenRenderbuffers(1, &rb);
      glBindRenderbuffer(GL_RENDERBUFFER, rb);
      if (samples > 1)
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
      else
        glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
      return rb;
    };
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const int samples = std::min(view.msaa, static_cast<int>(max_samples));
    ss_colour = renderbuffer(GL_RGBA8, ss_width, ss_height, samples);
    ss_depth = renderbuffer(GL_DEPTH_COMPONENT24, ss_width, ss_height, samples);
    glGenFramebuffers(1, &ss_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, ss_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ss_colour);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ss_depth);
    FIBERTWIN_DEMAND(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE,
                     "GL: the supersampled framebuffer is incomplete");
    out_colour = renderbuffer(GL_RGBA8, view.width, view.height, 1);
    glGenFramebuffers(1, &out_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, out_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, out_colour);
    FIBERTWIN_DEMAND(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE,
                     "GL: the output framebuffer is incomplete");
  }

  void setup_camera() {
    const Model& model = scene.model;
    for (const EnvelopeLayer& l : model.layers) {
      if (!lower || l.z_min_mm < lower->z_min_mm) lower = &l;
      if (!upper || l.z_max_mm > upper->z_max_mm) upper = &l;
    }
    const double l1 = model.alpha_length_mm;
    base_radius = model.pitch_mm > 0 ? std::min(0.45 * model.pitch_mm, l1 + 1.5) : l1 + 1.5;
    alpha_radius = std::max(0.15 * l1, 0.3);

    // The region: given, or every base with its reach.
    double cx = view.region_x_mm, cy = view.region_y_mm, hx = view.region_r_mm,
           hy = view.region_r_mm;
    if (!view.has_region) {
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (const Arm& a : scene.arms) {
        x0 = std::min(x0, a.base.x()), x1 = std::max(x1, a.base.x());
        y0 = std::min(y0, a.base.y()), y1 = std::max(y1, a.base.y());
      }
      if (scene.arms.empty()) x0 = x1 = y0 = y1 = 0;
      const double reach = model.reach_mm() + 1;
      cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
      hx = (x1 - x0) / 2 + reach, hy = (y1 - y0) / 2 + reach;
    }
    const double aspect = static_cast<double>(view.width) / view.height;
    // Half extents that hold the region with the image's aspect.
    const double half_h = std::max(hy, hx / aspect) * (view.has_region ? 1.0 : 1.02);
    const double half_w = half_h * aspect;
    mm_per_pixel = 2 * half_h / view.height;
    const double top_z = upper ? upper->z_max_mm : 10;

    if (view.kind == ViewKind::kTop) {
      // Orthographic, looking down -z; higher z is nearer (smaller depth).
      Mat4 m = Mat4::Identity();
      m(0, 0) = static_cast<float>(1 / half_w);
      m(0, 3) = static_cast<float>(-cx / half_w);
      m(1, 1) = static_cast<float>(1 / half_h);
      m(1, 3) = static_cast<float>(-cy / half_h);
      const double depth = 4 * (top_z + 10);
      m(2, 2) = static_cast<float>(-1 / depth);
      m(2, 3) = static_cast<float>(top_z / 2 / depth);
      mvp = m;
      z_scale = 1;
    } else {
      // From the south, 40 degrees above the plane; heights exaggerated on large regions so
      // that the two layers stay visible.
      const double radius = std::max(half_w, half_h);
      z_scale = static_cast<float>(std::max(1.0, radius / 250.0));
      const double elevation = 40.0 * kRadPerDeg;
      const double fov = 35.0 * kRadPerDeg;
      const double distance =
          0.9 * std::max(hx, hy) / std::tan(fov / 2) * std::max(1.0, 1.0 / aspect);
      const Vec3f centre(static_cast<float>(cx), static_cast<float>(cy), 0);
      const Vec3f eye =
          centre + static_cast<float>(distance) * Vec3f(0, static_cast<float>(-std::cos(elevation)),
                                                        static_cast<float>(std::sin(elevation)));
      mvp = perspective(static_cast<float>(fov), static_cast<float>(aspect),
                        static_cast<float>(distance * 0.2), static_cast<float>(distance * 3)) *
            look_at(eye, centre, Vec3f(0, 0, 1));
    }
  }

  // Drawing order, lowest first: the top view paints in this order without a depth test.
  enum Kind {
    kHighlight,
    kBase,
    kTarget,
    kAlphaArm,
    kLink,
    kLowerLayer,
    kUpperLayer,
    kFiber,
    kKinds
  };
  std::array<std::vector<Instance>, kKinds> buckets;

  void add(Kind kind, Vec2 a, Vec2 b, double radius, double z0, double z1, Rgb c, bool lit) {
    buckets[kind].push_back(
        {static_cast<float>(a.x()), static_cast<float>(a.y()), static_cast<float>(b.x()),
         static_cast<float>(b.y()), static_cast<float>(radius), static_cast<float>(z0),
         static_cast<float>(z1), 0, c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, lit ? 1.0f : 0.0f});
  }

  static Rgb scaled(Rgb c, double k) {
    return {static_cast<uint8_t>(c.r * k), static_cast<uint8_t>(c.g * k),
            static_cast<uint8_t>(c.b * k)};
  }

  void build_instances(const Snapshot& s) {
    for (auto& b : buckets) b.clear();
    mesh.clear();
    const double px = mm_per_pixel;
    const double fiber_r = std::max(0.5, 1.5 * px), target_r = std::max(0.8, 2.0 * px);
    const double z_low = lower ? lower->z_min_mm : 2, z_low_top = lower ? lower->z_max_mm : 5;
    const double z_up = upper ? upper->z_min_mm : 6, z_top = upper ? upper->z_max_mm : 10;
    const Rgb base_c = rgb(52, 56, 66);
    for (size_t i = 0; i < scene.arms.size(); ++i) {
      const Arm& arm = scene.arms[i];
      const JointPose pose = i < s.poses.size() ? s.poses[i] : scene.start[i];
      const Rgb c = i < s.status.size() ? status_colour(s.status[i]) : status_colour(Status::kIdle);
      if (highlighted[i])
        add(kHighlight, arm.base, arm.base,
            (arm.fixed() ? arm.fixed_radius : base_radius) + std::max(1.5, 3 * px), -0.3, -0.1,
            highlight_colour(), false);
      if (arm.fixed()) {  // a post through every layer, drawn as what it is
        add(kUpperLayer, arm.base, arm.base, arm.fixed_radius, -0.2, z_top, obstacle_colour(),
            false);
        continue;
      }
      add(kBase, arm.base, arm.base, base_radius, -0.2, 0.0, base_c, false);
      if (const int t = scene.target_of[i]; t >= 0) {
        const Vec2 p = scene.targets.targets[static_cast<size_t>(t)].position;
        add(kTarget, p, p, target_r, 0.0, 0.2, target_colour(), false);
      }
      const Vec2 elbow = elbow_position(arm, pose.alpha);
      const Vec2 fiber = fiber_position(arm, pose);
      if (view.bodies) {  // the bodies instead of the envelope, the fiber's marker on top
        add_bodies(arm, pose, c, base_c);
        add(kFiber, fiber, fiber, fiber_r, z_top, z_top + 0.3, fiber_colour(), false);
        continue;
      }
      add(kAlphaArm, arm.base, elbow, alpha_radius, 0.2, z_low, scaled(c, 0.55), true);
      // The beta arm: a thin link at the lower height rising to the upper one, and the
      // envelope capsule of each layer at its height band.
      add(kLink, elbow, fiber, 0.6 * alpha_radius, z_low, z_up, scaled(c, 0.7), true);
      for (const EnvelopeLayer& layer : scene.model.layers) {
        const Capsule cap = layer_capsule(arm, layer, pose);
        const bool is_upper = &layer == upper;
        add(is_upper ? kUpperLayer : kLowerLayer, cap.a, cap.b, cap.radius, layer.z_min_mm,
            layer.z_max_mm, is_upper ? c : scaled(c, 0.8), true);
      }
      add(kFiber, fiber, fiber, fiber_r, z_top, z_top + 0.3, fiber_colour(), false);
      (void)z_low_top;
    }
    instances.clear();
    for (const auto& b : buckets) instances.insert(instances.end(), b.begin(), b.end());
  }

  Image draw(const Snapshot& s) {
    build_instances(s);
    glBindBuffer(GL_ARRAY_BUFFER, instance_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(Instance)),
                 instances.data(), GL_STREAM_DRAW);
    glBindFramebuffer(GL_FRAMEBUFFER, ss_fbo);
    glViewport(0, 0, ss_width, ss_height);
    const Rgb bg = background_colour();
    glClearColor(bg.r / 255.0f, bg.g / 255.0f, bg.b / 255.0f, 1);
    glClearDepth(1);
    const bool top = view.kind == ViewKind::kTop;
    // Seen from straight above, painting in height order is exact: no depth buffer traffic.
    if (top) {
      glDisable(GL_DEPTH_TEST);
      glClear(GL_COLOR_BUFFER_BIT);
    } else {
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    }
    glUseProgram(program);
    glUniformMatrix4fv(glGetUniformLocation(program, "mvp"), 1, GL_FALSE, mvp.data());
    glUniform1f(glGetUniformLocation(program, "z_scale"), z_scale);
    const Vec3f light = top ? Vec3f(0, 0, 1) : Vec3f(-0.35f, -0.6f, 0.75f).normalized();
    glUniform3f(glGetUniformLocation(program, "light"), light.x(), light.y(), light.z());
    glUniform1f(glGetUniformLocation(program, "ambient"), top ? 0.4f : 0.35f);
    glBindVertexArray(vao);
    // Seen from straight above only the top caps are visible.
    glDrawElementsInstanced(GL_TRIANGLES, top ? cap_indices : all_indices, GL_UNSIGNED_SHORT,
                            nullptr, static_cast<GLsizei>(instances.size()));
    if (!mesh.empty()) {
      glUseProgram(mesh_program);
      glUniformMatrix4fv(glGetUniformLocation(mesh_program, "mvp"), 1, GL_FALSE, mvp.data());
      glUniform1f(glGetUniformLocation(mesh_program, "z_scale"), z_scale);
      glUniform3f(glGetUniformLocation(mesh_program, "light"), light.x(), light.y(), light.z());
      glUniform1f(glGetUniformLocation(mesh_program, "ambient"), 0.35f);
      glBindVertexArray(mesh_vao);
      glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.size() * sizeof(float)),
                   mesh.data(), GL_STREAM_DRAW);
      glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(mesh.size() / 9));
    }
    // Downsample: a linear blit at half size averages each 2x2 block.
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ss_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, out_fbo);
    glBlitFramebuffer(0, 0, ss_width, ss_height, 0, 0, view.width, view.height, GL_COLOR_BUFFER_BIT,
                      ss_width == view.width ? GL_NEAREST : GL_LINEAR);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, out_fbo);
    // RGBA matches the renderbuffer, so Mesa copies instead of converting pixel by pixel; the
    // rows come bottom-up and are flipped while dropping alpha.
    Image image(view.width, view.height);
    readback.resize(static_cast<size_t>(view.width) * view.height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, view.width, view.height, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
    for (int y = 0; y < view.height; ++y) {
      const uint8_t* src =
          readback.data() + static_cast<size_t>(view.height - 1 - y) * view.width * 4;
      uint8_t* dst = image.rgb.data() + static_cast<size_t>(y) * view.width * 3;
      for (int x = 0; x < view.width; ++x, src += 4, dst += 3)
        dst[0] = src[0], dst[1] = src[1], dst[2] = src[2];
    }
    FIBERTWIN_DEMAND(glGetError() == GL_NO_ERROR, "GL: an error occurred while drawing a frame");
    if (view.overlay) draw_overlay(image, s);
    return image;
  }

  void draw_overlay(Image& image, const Snapshot& s) const {
    const int scale = view.height >= 600 ? 2 : 1;
    const int line = (internal::kGlyphHeight + 3) * scale;
    char text[160];
    int stalled = 0, deadlocked = 0, contact = 0;
    for (Status st : s.status) {
      stalled += st == Status::kStalled;
      deadlocked += st == Status::kDeadlocked;
      contact += st == Status::kContact;
    }
    std::snprintf(text, sizeof text, "t = %.2f s   converged %d/%d   moving %d", s.t_s, s.converged,
                  s.targets, s.moving);
    std::string first = text;
    if (stalled) first += "   stalled " + std::to_string(stalled);
    if (deadlocked) first += "   deadlocked " + std::to_string(deadlocked);
    if (contact) first += "   contact " + std::to_string(contact);
    const std::string& name = scene.name;
    const int w =
        std::max(internal::text_width(first, scale), internal::text_width(name, scale)) + 8 * scale;
    internal::shade_rect(image, 0, 0, w, 2 * line + 4 * scale, 0.35);
    internal::draw_text(image, 4 * scale, 3 * scale, first, scale, rgb(235, 235, 235));
    internal::draw_text(image, 4 * scale, 3 * scale + line, name, scale, rgb(170, 180, 200));
    // Legend along the bottom.
    const std::pair<const char*, Status> legend[] = {
        {"moving", Status::kMoving},   {"converged", Status::kConverged},
        {"stalled", Status::kStalled}, {"deadlocked", Status::kDeadlocked},
        {"contact", Status::kContact}, {"no target", Status::kIdle}};
    int x = 4 * scale;
    const int y = image.height - line - 2 * scale;
    internal::shade_rect(image, 0, y - 2 * scale, image.width, line + 4 * scale, 0.35);
    for (const auto& [label, st] : legend) {
      internal::fill_rect(image, x, y, 7 * scale, 7 * scale, status_colour(st));
      x += 10 * scale;
      internal::draw_text(image, x, y, label, scale, rgb(220, 220, 220));
      x += internal::text_width(label, scale) + 12 * scale;
    }
  }

  void project(double x, double y, double z, double& column, double& row) const {
    const Eigen::Vector4f clip = mvp * Eigen::Vector4f(static_cast<float>(x), static_cast<float>(y),
                                                       static_cast<float>(z) * z_scale, 1.0f);
    const double nx = clip.x() / clip.w(), ny = clip.y() / clip.w();
    column = (nx + 1) / 2 * view.width;
    row = (1 - ny) / 2 * view.height;
  }
};

Renderer::Renderer(const Scene& scene, const ViewOptions& view) {
  if (view.width < 16 || view.height < 16 || view.width > 8192 || view.height > 8192)
    throw InputError("--size: expected between 16x16 and 8192x8192, got " +
                         std::to_string(view.width) + "x" + std::to_string(view.height),
                     ExitCode::kUsage);
  if (view.has_region && !(view.region_r_mm > 0 && std::isfinite(view.region_r_mm)))
    throw InputError("--region: the radius must be a positive number of mm", ExitCode::kUsage);
  impl_ = std::make_unique<Impl>(scene, view);
}

Renderer::~Renderer() = default;

Image Renderer::render(const Snapshot& snapshot) {
  return impl_->draw(snapshot);
}

void Renderer::project(double x_mm, double y_mm, double z_mm, double& column, double& row) const {
  impl_->project(x_mm, y_mm, z_mm, column, row);
}

}  // namespace fibertwin::render
