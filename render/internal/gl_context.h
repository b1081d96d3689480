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

// The GL and OSMesa functions the renderer calls, taken from libOSMesa when the first context
// is made. The declarations above give their types only: nothing links against them.
// clang-format off
#define FIBERTWIN_GL_FUNCTIONS(X)                                                                \
  X(glAttachShader) X(glBindBuffer) X(glBindFramebuffer) X(glBindRenderbuffer)                   \
  X(glBindVertexArray) X(glBlitFramebuffer) X(glBufferData) X(glCheckFramebufferStatus)          \
  X(glClear) X(glClearColor) X(glClearDepth) X(glCompileShader) X(glCreateProgram)               \
  X(glCreateShader) X(glDeleteBuffers) X(glDeleteFramebuffers) X(glDeleteProgram)                \
  X(glDeleteRenderbuffers) X(glDeleteShader) X(glDeleteVertexArrays) X(glDepthFunc) X(glDisable) \
  X(glDrawArrays) X(glDrawElementsInstanced) X(glEnable) X(glEnableVertexAttribArray)        \
  X(glFramebufferRenderbuffer) X(glGenBuffers) X(glGenFramebuffers) X(glGenRenderbuffers)        \
  X(glGenVertexArrays) X(glGetError) X(glGetIntegerv) X(glGetProgramInfoLog) X(glGetProgramiv)   \
  X(glGetShaderInfoLog) X(glGetShaderiv) X(glGetUniformLocation) X(glLinkProgram)                \
  X(glPixelStorei) X(glReadPixels) X(glRenderbufferStorage) X(glRenderbufferStorageMultisample)  \
  X(glShaderSource) X(glUniform1f) X(glUniform3f) X(glUniformMatrix4fv) X(glUseProgram)          \
  X(glVertexAttribDivisor) X(glVertexAttribPointer) X(glViewport) X(OSMesaCreateContextAttribs)  \
  X(OSMesaDestroyContext) X(OSMesaMakeCurrent)
// clang-format on

namespace fibertwin::render {

// A pointer per function, named as the function: every call from render/ code finds the
// pointer (the nearer scope) before the global declaration; a call from outside render/'s
// namespace would name the real function and fail to link, as OSMesa is not linked.
#define FIBERTWIN_GL_POINTER(name) inline decltype(&::name) name = nullptr;
FIBERTWIN_GL_FUNCTIONS(FIBERTWIN_GL_POINTER)
#undef FIBERTWIN_GL_POINTER

}  // namespace fibertwin::render

namespace fibertwin::render::internal {

/// Opens libOSMesa and sets the pointers, once per process; throws InputError naming the
/// library when it is missing (a command that renders nothing never needs it).
void load_gl();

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
