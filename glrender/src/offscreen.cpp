#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <sstream>

#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica::gl {
namespace {

constexpr const char* kVertex = R"(#version 450 core
layout(location = 0) in vec3 centre;
layout(location = 1) in vec3 normal;
layout(location = 2) in float radius;
layout(location = 3) in vec4 colour;
uniform mat4 view_proj;
sample out vec2 local;
flat out vec4 tint;
void main() {
  // A quad in the disk's own plane: the rasteriser gives every pixel the plane's exact depth.
  vec2 c = vec2((gl_VertexID & 1) == 0 ? -1.0 : 1.0, (gl_VertexID & 2) == 0 ? -1.0 : 1.0);
  vec3 n = normalize(normal);
  vec3 a = normalize(abs(n.x) < 0.9 ? cross(n, vec3(1, 0, 0)) : cross(n, vec3(0, 1, 0)));
  vec3 b = cross(n, a);
  local = c;
  tint = colour;
  gl_Position = view_proj * vec4(centre + radius * (c.x * a + c.y * b), 1.0);
}
)";

constexpr const char* kFragment = R"(#version 450 core
sample in vec2 local;  // per sample: the disk's edge is anti-aliased by the multisampling
flat in vec4 tint;
out vec4 frag;
void main() {
  if (dot(local, local) > 1.0) discard;
  frag = tint;
}
)";

std::string egl_error(const char* what) {
  std::ostringstream s;
  s << what << " failed (EGL error 0x" << std::hex << eglGetError() << ")";
  return s.str();
}

GLuint compile(GLenum type, const char* source) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw Error(FileLoc("glrender"), std::string("shader compilation failed: ") + log);
  }
  return s;
}

}  // namespace

struct OffscreenRenderer::State {
  int width = 0, height = 0;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0, fbo = 0, colour = 0;
  GLuint program = 0, vao = 0, buffer = 0;
  GLint view_proj = -1;
};

OffscreenRenderer::OffscreenRenderer(int width, int height) : s_(std::make_unique<State>()) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error(FileLoc("glrender"), "image size " + std::to_string(width) + " x " +
                                         std::to_string(height) +
                                         " is outside 1 .. 16384 pixels a side");
  s_->width = width;
  s_->height = height;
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

  // 4x multisampled colour and depth, resolved into a plain colour buffer to read back.
  glGenRenderbuffers(1, &s_->msaa_colour);
  glBindRenderbuffer(GL_RENDERBUFFER, s_->msaa_colour);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8, width, height);
  glGenRenderbuffers(1, &s_->msaa_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, s_->msaa_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_DEPTH_COMPONENT32F, width, height);
  glGenFramebuffers(1, &s_->msaa_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, s_->msaa_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s_->msaa_colour);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, s_->msaa_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error(FileLoc("glrender"), "multisampled framebuffer incomplete");
  glGenRenderbuffers(1, &s_->colour);
  glBindRenderbuffer(GL_RENDERBUFFER, s_->colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glGenFramebuffers(1, &s_->fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, s_->fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s_->colour);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error(FileLoc("glrender"), "resolve framebuffer incomplete");

  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  s_->program = glCreateProgram();
  glAttachShader(s_->program, vs);
  glAttachShader(s_->program, fs);
  glLinkProgram(s_->program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint linked = 0;
  glGetProgramiv(s_->program, GL_LINK_STATUS, &linked);
  if (!linked) {
    char log[2048] = {};
    glGetProgramInfoLog(s_->program, sizeof log, nullptr, log);
    throw Error(FileLoc("glrender"), std::string("shader program does not link: ") + log);
  }
  s_->view_proj = glGetUniformLocation(s_->program, "view_proj");

  // One instance per disk: centre, normal, radius, colour.
  glGenVertexArrays(1, &s_->vao);
  glBindVertexArray(s_->vao);
  glGenBuffers(1, &s_->buffer);
  glBindBuffer(GL_ARRAY_BUFFER, s_->buffer);
  const GLsizei stride = sizeof(Disk);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Disk, centre)));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Disk, normal)));
  glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Disk, radius)));
  glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Disk, colour)));
  for (GLuint a = 0; a < 4; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribDivisor(a, 1);
  }
}

OffscreenRenderer::~OffscreenRenderer() {
  if (s_->display == EGL_NO_DISPLAY) return;
  if (s_->context != EGL_NO_CONTEXT) {
    eglMakeCurrent(s_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(s_->display, s_->context);
  }
  eglTerminate(s_->display);
}

std::string OffscreenRenderer::renderer() const {
  const GLubyte* r = glGetString(GL_RENDERER);
  return r ? reinterpret_cast<const char*>(r) : "unknown";
}

Image OffscreenRenderer::render(const std::vector<ViewDisks>& layers, const Camera& camera,
                                const glm::vec4& background) {
  const double aspect = double(s_->width) / s_->height;
  // Near and far planes from the disks themselves, so depth precision goes where they are.
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  const glm::dvec3 f = camera.forward();
  for (const auto& l : layers)
    for (const auto* set : {&l.occluders, &l.silhouettes, &l.halftone})
      for (const Disk& d : *set) {
        const double z = glm::dot(glm::dvec3(d.centre) - camera.eye, f);
        lo = std::min(lo, z - d.radius);
        hi = std::max(hi, z + d.radius);
      }
  if (!(hi > 0)) lo = 1, hi = 2;
  const double near = std::max(lo * 0.98, hi * 1e-4), far = hi * 1.02;
  glm::dmat4 proj;
  if (camera.projection == Projection::perspective) {
    proj = glm::perspective(glm::radians(camera.fov_deg), aspect, near, far);
  } else {
    const double h = 0.5 * camera.height_mm;
    proj = glm::ortho(-h * aspect, h * aspect, -h, h, std::max(0.0, lo - 1.0), hi + 1.0);
  }
  const glm::mat4 view_proj(proj * camera.view_matrix());

  glBindFramebuffer(GL_FRAMEBUFFER, s_->msaa_fbo);
  glViewport(0, 0, s_->width, s_->height);
  glClearColor(background.r, background.g, background.b, background.a);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_MULTISAMPLE);
  glEnable(GL_SAMPLE_SHADING);
  glMinSampleShading(1.0f);
  glUseProgram(s_->program);
  glUniformMatrix4fv(s_->view_proj, 1, GL_FALSE, glm::value_ptr(view_proj));
  glBindVertexArray(s_->vao);
  glBindBuffer(GL_ARRAY_BUFFER, s_->buffer);
  auto draw = [&](const std::vector<Disk>& disks, GLenum depth_func) {
    if (disks.empty()) return;
    glDepthFunc(depth_func);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(disks.size() * sizeof(Disk)),
                 disks.data(), GL_STREAM_DRAW);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(disks.size()));
  };
  for (const auto& l : layers) {
    draw(l.occluders, GL_LESS);
    draw(l.silhouettes, GL_LEQUAL);
    draw(l.halftone, GL_LEQUAL);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, s_->msaa_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s_->fbo);
  glBlitFramebuffer(0, 0, s_->width, s_->height, 0, 0, s_->width, s_->height, GL_COLOR_BUFFER_BIT,
                    GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, s_->fbo);
  Image image;
  image.width = s_->width;
  image.height = s_->height;
  image.rgba.resize(static_cast<std::size_t>(s_->width) * s_->height * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, s_->width, s_->height, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  // OpenGL's rows run bottom-up; images top-down.
  const std::size_t row = static_cast<std::size_t>(s_->width) * 4;
  for (int y = 0; y < s_->height / 2; ++y)
    std::swap_ranges(image.rgba.begin() + y * row, image.rgba.begin() + (y + 1) * row,
                     image.rgba.begin() + (s_->height - 1 - y) * row);
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    throw Error(FileLoc("glrender"), "OpenGL error 0x" + std::to_string(e) + " while drawing");
  return image;
}

}  // namespace fabrica::gl
