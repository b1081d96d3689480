#include "render/internal/gl_context.h"

#include "models/error.h"
#include "render/internal/shared_library.h"

namespace fibertwin::render::internal {

void load_gl() {
  // Thread-safe once: the first context of the process opens the library.
  static const bool loaded = [] {
    static const SharedLibrary osmesa(FIBERTWIN_SONAME_OSMESA, "libosmesa6");
#define FIBERTWIN_GL_BIND(name) osmesa.bind(render::name, #name);
    FIBERTWIN_GL_FUNCTIONS(FIBERTWIN_GL_BIND)
#undef FIBERTWIN_GL_BIND
    return true;
  }();
  (void)loaded;
}

GlContext::GlContext(int width, int height) : buffer_(static_cast<size_t>(width) * height * 4) {
  load_gl();
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         4,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         5,
                         0};
  context_ = OSMesaCreateContextAttribs(attribs, nullptr);
  FIBERTWIN_DEMAND(context_ != nullptr,
                   "OSMesa: cannot create a 4.5 core profile context (is Mesa >= 17?)");
  if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(context_);
    throw InternalError("OSMesa: cannot make the context current");
  }
}

GlContext::~GlContext() {
  OSMesaDestroyContext(context_);
}

namespace {
GLuint compile(GLenum kind, const char* source) {
  const GLuint shader = glCreateShader(kind);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw InternalError(std::string("GL shader does not compile: ") + log);
  }
  return shader;
}
}  // namespace

GLuint link_program(const char* vertex_source, const char* fragment_source) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment_source);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    throw InternalError(std::string("GL program does not link: ") + log);
  }
  return program;
}

}  // namespace fibertwin::render::internal
