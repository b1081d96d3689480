// The OSMesa context and the few GL helpers the renderer needs. Internal to render/.
#pragma once

// Private to render/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_RENDER
#error "render/internal/ is private to render/ and its tests: include a public header"
#endif

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <string>
#include <vector>

namespace fibertwin::render::internal {

/// A 4.5 core profile OSMesa context made current on construction. llvmpipe renders with its
/// own threads; all GL calls of one context must come from the thread that created it.
class GlContext {
 public:
  GlContext(int width, int height);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;  // the default framebuffer; we draw into FBOs instead
};

/// Compiles and links a vertex and a fragment shader; throws InternalError with the log.
GLuint link_program(const char* vertex_source, const char* fragment_source);

}  // namespace fibertwin::render::internal
