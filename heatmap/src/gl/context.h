// Headless OpenGL for the `gl` baker and reviewer renders (internal to heatmap/): an OpenGL 4.5 core
// context on EGL with no window and no surface, and the few helpers every GL pass needs. Entry
// points come from a glad2 loader generated at build time, which opens libEGL.so.1 at run time, so
// a machine without EGL still runs everything else and gets a message saying why GL is missing.
//
// Platforms, in order: Mesa's surfaceless platform (EGL_PLATFORM_SURFACELESS_MESA: llvmpipe on a
// machine without a GPU, or the GPU's Mesa driver), then each EGL device (EGL_EXT_platform_device:
// NVIDIA's driver). The context is current on the thread that created it; GL calls must come from
// that thread.
#pragma once

#include <glad/egl.h>
#include <glad/gl.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "regard/core/status.h"

namespace regard::heatmap::gl {

class Context {
 public:
  static Result<std::unique_ptr<Context>> Create();
  // This thread's context, made on first use and kept until the process ends (bakers come and go;
  // Mesa's llvmpipe keeps compiled shader variants per context, and tearing contexts down and up
  // again only repeats that work). Current on this thread whenever it returns.
  static Result<Context*> ForThisThread();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const std::string& platform() const { return platform_; }  // "surfaceless" or "device N"
  const std::string& renderer() const {
    return renderer_;
  }  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  const std::string& version() const { return version_; }  // GL_VERSION
  bool HasExtension(const std::string& name) const;

 private:
  Context() = default;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string platform_, renderer_, version_;
  std::vector<std::string> extensions_;
};

// One shader stage's source and a name for messages ("bake.frag").
struct Stage {
  GLenum type;
  std::string name, source;
};

// Compiles and links the stages into a program. A compile error names the stage and the line of
// the first error ("bake.frag:12: 'sigma' : undeclared identifier"); a link error the program.
Result<GLuint> BuildProgram(const std::string& program, const std::vector<Stage>& stages);

// OkStatus, or an internal error naming `what` and the GL error code (GL_INVALID_OPERATION, ...).
Status CheckGl(const std::string& what);

}  // namespace regard::heatmap::gl
