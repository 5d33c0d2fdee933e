#include "context.h"

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

namespace regard::heatmap::gl {
namespace {

// Keeps every library loaded so far (the EGL vendor library and the driver it opened) mapped until
// the process ends. eglTerminate lets the driver be unloaded while it still holds allocations of its
// own; LeakSanitizer, looking at exit, then reports them from an "<unknown module>" that no
// suppression can name. Pinned, they stay attributed to the driver (tests/lsan.supp).
void PinLoadedLibraries() {
  std::vector<std::string> names;  // listed first: dlopen may not run inside dl_iterate_phdr
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* out) {
        if (info->dlpi_name && *info->dlpi_name)
          static_cast<std::vector<std::string>*>(out)->emplace_back(info->dlpi_name);
        return 0;
      },
      &names);
  for (const std::string& n : names)
    if (void* h = dlopen(n.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE)) dlclose(h);
}

std::string EglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      break;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04x", static_cast<unsigned>(e));
  return buf;
}

Status Unavailable(const std::string& why) { return Unsupported("OpenGL on headless EGL: " + why); }

}  // namespace

Result<std::unique_ptr<Context>> Context::Create() {
  if (!gladLoaderLoadEGL(EGL_NO_DISPLAY))
    return Unavailable(
        "libEGL.so.1 cannot be loaded (Debian: libegl1 with libegl-mesa0 and libgl1-mesa-dri)");
  std::unique_ptr<Context> c(new Context());
  std::string tried;
  auto init = [&](EGLDisplay d, const std::string& name) {
    if (d == EGL_NO_DISPLAY) {
      tried += " " + name + ": no display (" + EglErrorName(eglGetError()) + ");";
      return false;
    }
    EGLint major = 0, minor = 0;
    if (!eglInitialize(d, &major, &minor)) {
      tried += " " + name + ": eglInitialize failed (" + EglErrorName(eglGetError()) + ");";
      return false;
    }
    c->display_ = d;
    c->platform_ = name;
    return true;
  };
  if (GLAD_EGL_EXT_platform_base && GLAD_EGL_MESA_platform_surfaceless)
    init(eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
         "surfaceless");
  if (c->display_ == EGL_NO_DISPLAY && GLAD_EGL_EXT_platform_base && GLAD_EGL_EXT_device_enumeration) {
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (eglQueryDevicesEXT(16, devices, &n))
      for (EGLint i = 0; i < n && c->display_ == EGL_NO_DISPLAY; ++i)
        init(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr),
             "device " + std::to_string(i));
  }
  if (c->display_ == EGL_NO_DISPLAY)
    return Unavailable("no EGL display without a window system:" +
                       (tried.empty() ? std::string(" none offered") : tried));
  // The display's own extensions and entry points.
  if (!gladLoaderLoadEGL(c->display_))
    return Unavailable("cannot load EGL's entry points for " + c->platform_);
  if (!eglBindAPI(EGL_OPENGL_API))
    return Unavailable("desktop OpenGL is not offered (" + EglErrorName(eglGetError()) + ")");
  // No window, so no window configs (eglChooseConfig's default): a pbuffer-capable one, or none
  // at all where the display allows contexts without a config.
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(c->display_, config_attribs, &config, 1, &configs) || configs < 1) {
    if (!GLAD_EGL_KHR_no_config_context)
      return Unavailable("no EGL config for desktop OpenGL on " + c->platform_);
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    4,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  c->context_ = eglCreateContext(c->display_, config, EGL_NO_CONTEXT, context_attribs);
  if (c->context_ == EGL_NO_CONTEXT)
    return Unavailable("no OpenGL 4.5 core context on " + c->platform_ + " (" + EglErrorName(eglGetError()) +
                       ")");
  if (!eglMakeCurrent(c->display_, EGL_NO_SURFACE, EGL_NO_SURFACE, c->context_))
    return Unavailable("the context cannot be made current without a surface (" +
                       EglErrorName(eglGetError()) + ")");
  PinLoadedLibraries();
  if (!gladLoadGL(reinterpret_cast<GLADloadfunc>(eglGetProcAddress)))
    return Unavailable("cannot load OpenGL's entry points");
  auto str = [](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return std::string(s ? s : "");
  };
  c->renderer_ = str(GL_RENDERER);
  c->version_ = str(GL_VERSION);
  GLint n = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i)
    if (const auto* e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i))))
      c->extensions_.emplace_back(e);
  return c;
}

Result<Context*> Context::ForThisThread() {
  thread_local Context* context = nullptr;  // never destroyed: see the header
  thread_local std::string error;
  if (context) {
    eglMakeCurrent(context->display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context->context_);
    return context;
  }
  if (!error.empty()) return Unsupported(error);
  auto made = Create();
  if (!made.ok()) {
    error = made.status().message();
    return made.status();
  }
  context = made->release();
  // Kept reachable after its thread ends too (a worker's): contexts are made once per thread, few.
  static std::mutex mu;
  static std::vector<Context*>* all = new std::vector<Context*>;
  std::lock_guard<std::mutex> lock(mu);
  all->push_back(context);
  return context;
}

Context::~Context() {
  if (display_ == EGL_NO_DISPLAY) return;
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
  eglTerminate(display_);
}

bool Context::HasExtension(const std::string& name) const {
  return std::find(extensions_.begin(), extensions_.end(), name) != extensions_.end();
}

Result<GLuint> BuildProgram(const std::string& program, const std::vector<Stage>& stages) {
  std::vector<GLuint> shaders;
  auto cleanup = [&] {
    for (GLuint s : shaders) glDeleteShader(s);
  };
  for (const Stage& st : stages) {
    const GLuint s = glCreateShader(st.type);
    shaders.push_back(s);
    const char* src = st.source.c_str();
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (ok) continue;
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    log.resize(log.find('\0') == std::string::npos ? log.size() : log.find('\0'));
    // Drivers write "0:12(5): error: ..." (Mesa) or "0(12) : error ..." (NVIDIA): keep the first
    // line, name the stage and the line.
    std::string first = log.substr(0, log.find('\n'));
    int line = 0;
    if (std::sscanf(first.c_str(), "0:%d", &line) != 1) std::sscanf(first.c_str(), "0(%d)", &line);
    cleanup();
    return InvalidArgument(st.name + ":" + std::to_string(line) + ": " + first);
  }
  const GLuint p = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(p, s);
  glLinkProgram(p);
  cleanup();
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    return InvalidArgument(program + ": link error: " + log.substr(0, log.find('\n')));
  }
  return p;
}

Status CheckGl(const std::string& what) {
  const GLenum e = glGetError();
  if (e == GL_NO_ERROR) return OkStatus();
  const char* name = e == GL_INVALID_ENUM        ? "GL_INVALID_ENUM"
                     : e == GL_INVALID_VALUE     ? "GL_INVALID_VALUE"
                     : e == GL_INVALID_OPERATION ? "GL_INVALID_OPERATION"
                     : e == GL_OUT_OF_MEMORY     ? "GL_OUT_OF_MEMORY"
                                                 : "a GL error";
  while (glGetError() != GL_NO_ERROR) {
  }
  return Internal(what + ": " + name);
}

}  // namespace regard::heatmap::gl
