// The offscreen renderer: its own surfaceless EGL context (Mesa's EGL_PLATFORM_SURFACELESS_MESA)
// and a Drawer in it.
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <memory>
#include <sstream>

#include "drawer.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica::gl {
namespace {

std::string egl_error(const char* what) {
  std::ostringstream s;
  s << what << " failed (EGL error 0x" << std::hex << eglGetError() << ")";
  return s.str();
}

}  // namespace

struct OffscreenRenderer::State {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::unique_ptr<Drawer> drawer;
};

OffscreenRenderer::OffscreenRenderer(int width, int height, bool layers)
    : s_(std::make_unique<State>()) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error(FileLoc("glrender"), "image size " + std::to_string(width) + " x " +
                                         std::to_string(height) +
                                         " is outside 1 .. 16384 pixels a side");
  s_->display =
      eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (s_->display == EGL_NO_DISPLAY)
    throw Error(FileLoc("glrender"), egl_error("eglGetPlatformDisplay(surfaceless)"));
  EGLint major = 0, minor = 0;
  if (!eglInitialize(s_->display, &major, &minor))
    throw Error(FileLoc("glrender"), egl_error("eglInitialize"));
  if (!eglBindAPI(EGL_OPENGL_API))
    throw Error(FileLoc("glrender"), egl_error("eglBindAPI(OpenGL)"));
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  s_->context = eglCreateContext(s_->display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (s_->context == EGL_NO_CONTEXT)
    throw Error(FileLoc("glrender"), egl_error("creating an OpenGL 4.5 core context"));
  if (!eglMakeCurrent(s_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, s_->context))
    throw Error(FileLoc("glrender"), egl_error("eglMakeCurrent"));
  s_->drawer = std::make_unique<Drawer>(width, height, layers);
}

OffscreenRenderer::~OffscreenRenderer() {
  if (s_->display == EGL_NO_DISPLAY) return;
  // Its GL objects, with its own context current (a renderer made after it made its own so).
  if (s_->context != EGL_NO_CONTEXT)
    eglMakeCurrent(s_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, s_->context);
  s_->drawer.reset();
  if (s_->context != EGL_NO_CONTEXT) {
    eglMakeCurrent(s_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(s_->display, s_->context);
  }
  eglTerminate(s_->display);
}

void OffscreenRenderer::make_current() const {
  // Each renderer draws in its own context: with two alive, the one made last was current, and
  // the other's draws went to it, among its buffers.
  if (eglGetCurrentContext() != s_->context &&
      !eglMakeCurrent(s_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, s_->context))
    throw Error(FileLoc("glrender"), egl_error("eglMakeCurrent"));
}

std::string OffscreenRenderer::renderer() const {
  make_current();
  return renderer_name();
}

Image OffscreenRenderer::render(const std::vector<ViewDisks>& layers, const Camera& camera,
                                const glm::vec4& background, const Region& region) {
  make_current();
  s_->drawer->draw(layers, camera, background, region);
  return s_->drawer->read();
}

}  // namespace fabrica::gl
