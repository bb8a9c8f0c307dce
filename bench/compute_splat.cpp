// An experiment for issue 3's frame-time goal: is a compute shader that splats the occluder
// disks into a depth buffer of samples, with atomics, faster on llvmpipe than the rasteriser
// that glrender uses? Both draw the depth of the same oriented disks (one a point, radius = the
// mean spacing) of area-uniform points on a torus (R = 100 mm, r = 40 mm, axis z), face on and
// orthographic at 1920 x 1080, at the 4 sample positions a pixel of the driver's 4x
// multisampling:
// - raster: one triangle a disk, circumscribed about it (as glrender's occluders), instanced,
//   the point read from storage buffers; samples outside the disk discarded; depth only.
// - compute: one invocation a disk, looping over the samples of its ellipse's bounding box,
//   each sample's depth that of the disk's plane, kept by atomicMin in a storage buffer.
// - front end: the raster program with every triangle collapsed to a point (no area): what
//   llvmpipe's single-threaded front end (vertex shading, primitive assembly, culling) costs a
//   disk with nothing to set up or rasterise.
// - non-instanced: the raster program drawn as one run of 3 vertices a disk (gl_VertexID / 3),
//   not instances of 3, whole and collapsed.
// Each, for all points and for the front-facing ones alone, is timed from clearing to
// glFinish, median of --frames; the samples raster and compute cover are counted and compared.
//
// usage: bench_compute_splat [--frames F] [--points N]...   (default 5; 100000 1000000)
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

constexpr int kWidth = 1920, kHeight = 1080;
constexpr double kR = 100, kTube = 40, kPi = 3.14159265358979323846;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "bench_compute_splat: %s\n", what.c_str());
  std::exit(1);
}

GLuint program(std::initializer_list<std::pair<GLenum, const char*>> stages) {
  const GLuint p = glCreateProgram();
  for (const auto& [type, source] : stages) {
    const GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &source, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096];
      glGetShaderInfoLog(s, sizeof log, nullptr, log);
      fail(std::string("shader: ") + log);
    }
    glAttachShader(p, s);
    glDeleteShader(s);
  }
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) fail("link failed");
  return p;
}

// What both programs share: the points, the view (world x, y to pixels) and the disks' radius.
constexpr const char* kHead = R"(#version 450 core
layout(std430, binding = 0) readonly buffer Positions { float position[]; };
layout(std430, binding = 1) readonly buffer Normals { float normal[]; };
layout(std430, binding = 2) readonly buffer Members { uint member[]; };
uniform float scale;   // pixels a mm
uniform vec2 offset;   // the pixel of the world's origin
uniform float radius;  // mm
vec3 point_position(uint i) { return vec3(position[3u * i], position[3u * i + 1u], position[3u * i + 2u]); }
vec3 point_normal(uint i) { return vec3(normal[3u * i], normal[3u * i + 1u], normal[3u * i + 2u]); }
const float kEye = 1000.0;  // the eye's z; eye depth = kEye - z
)";

constexpr const char* kRasterVertex = R"(
sample out vec2 local;
uniform int collapse;
uniform int flat_draw;
void main() {
  const vec2 kCorners[3] = vec2[3](vec2(0.0, 2.0), vec2(-1.7320508, -1.0), vec2(1.7320508, -1.0));
  uint i = flat_draw != 0 ? member[gl_VertexID / 3] : member[gl_InstanceID];
  vec3 n = normalize(point_normal(i));
  vec3 a = normalize(abs(n.x) < 0.9 ? cross(n, vec3(1, 0, 0)) : cross(n, vec3(0, 1, 0)));
  vec3 b = cross(n, a);
  vec2 c = kCorners[flat_draw != 0 ? gl_VertexID % 3 : gl_VertexID];
  local = c;
  vec3 p = point_position(i) + radius * (c.x * a + c.y * b);
  vec2 px = p.xy * scale + offset;
  float depth = (kEye - p.z) / (2.0 * kEye);  // eye depth 0 .. 2000 mm to 0 .. 1
  gl_Position = vec4(px / vec2(float(%W%), float(%H%)) * 2.0 - 1.0, depth * 2.0 - 1.0, 1.0);
  if (collapse != 0) gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
)";

constexpr const char* kRasterFragment = R"(#version 450 core
sample in vec2 local;
void main() {
  if (dot(local, local) > 1.0) discard;
}
)";

constexpr const char* kCompute = R"(
layout(local_size_x = 64) in;
layout(std430, binding = 3) buffer Depth { uint depth[]; };  // (pixel, sample), float bits
uniform uint count;
uniform vec2 sample_at[4];  // the 4 samples' positions in a pixel
void main() {
  uint m = gl_GlobalInvocationID.x;
  if (m >= count) return;
  uint i = member[m];
  vec3 c = point_position(i);
  vec3 n = normalize(point_normal(i));
  if (abs(n.z) < 1e-4) return;  // edge on: no area
  // The disk's ellipse on screen: half extents radius * sqrt(1 - n.x^2), sqrt(1 - n.y^2).
  vec2 half_extent = radius * sqrt(max(vec2(0.0), 1.0 - n.xy * n.xy)) * scale;
  vec2 cp = c.xy * scale + offset;
  ivec2 lo = max(ivec2(floor(cp - half_extent)), ivec2(0));
  ivec2 hi = min(ivec2(floor(cp + half_extent)), ivec2(%W% - 1, %H% - 1));
  float r2 = radius * radius;
  for (int y = lo.y; y <= hi.y; ++y)
    for (int x = lo.x; x <= hi.x; ++x)
      for (int s = 0; s < 4; ++s) {
        vec2 d = ((vec2(x, y) + sample_at[s]) - cp) / scale;  // mm from the centre, in x, y
        float dz = -(n.x * d.x + n.y * d.y) / n.z;           // on the disk's plane
        if (dot(d, d) + dz * dz > r2) continue;
        uint bits = floatBitsToUint(kEye - (c.z + dz));
        uint k = (uint(y) * uint(%W%) + uint(x)) * 4u + uint(s);
        if (bits < depth[k]) atomicMin(depth[k], bits);
      }
}
)";

std::string sized(std::string s) {
  for (const auto& [key, value] :
       {std::pair<std::string, int>{"%W%", kWidth}, std::pair<std::string, int>{"%H%", kHeight}})
    for (std::size_t at; (at = s.find(key)) != std::string::npos;)
      s.replace(at, key.size(), std::to_string(value));
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
double timed(int frames, F&& frame) {
  std::vector<double> ms;
  frame();  // warm: the JIT, first touches
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    frame();
    glFinish();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return median(ms);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 5;
  std::vector<std::size_t> sizes;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--frames" && a + 1 < argc)
      frames = std::max(1, std::atoi(argv[++a]));
    else if (arg == "--points" && a + 1 < argc)
      sizes.push_back(std::strtoull(argv[++a], nullptr, 10));
    else {
      std::fprintf(stderr, "usage: bench_compute_splat [--frames F] [--points N]...\n");
      return 2;
    }
  }
  if (sizes.empty()) sizes = {100000, 1000000};

  const EGLDisplay display =
      eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, nullptr, nullptr) ||
      !eglBindAPI(EGL_OPENGL_API))
    fail("no surfaceless EGL display");
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  const EGLContext context =
      eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT ||
      !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
    fail("no OpenGL 4.5 core context");
  std::printf("renderer: %s\n", reinterpret_cast<const char*>(glGetString(GL_RENDERER)));

  // The rasteriser's target: 4x multisampled depth.
  GLuint fbo = 0, depth_rb = 0;
  glCreateFramebuffers(1, &fbo);
  glCreateRenderbuffers(1, &depth_rb);
  glNamedRenderbufferStorageMultisample(depth_rb, 4, GL_DEPTH_COMPONENT32F, kWidth, kHeight);
  glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
  glNamedFramebufferDrawBuffer(fbo, GL_NONE);
  if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    fail("incomplete framebuffer");
  float sample_at[8];
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  for (int s = 0; s < 4; ++s) glGetMultisamplefv(GL_SAMPLE_POSITION, s, sample_at + 2 * s);

  const std::string vs = sized(std::string(kHead) + kRasterVertex);
  const std::string cs = sized(std::string(kHead) + kCompute);
  const GLuint raster_program =
      program({{GL_VERTEX_SHADER, vs.c_str()}, {GL_FRAGMENT_SHADER, kRasterFragment}});
  const GLuint compute_program = program({{GL_COMPUTE_SHADER, cs.c_str()}});
  // A full-screen triangle just before the far plane: the samples it passes at LESS are those
  // no disk covered.
  const GLuint far_program = program({{GL_VERTEX_SHADER, R"(#version 450 core
void main() {
  vec2 c = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(c, 0.9999, 1.0);
}
)"},
                                      {GL_FRAGMENT_SHADER, R"(#version 450 core
void main() {}
)"}});
  GLuint vao = 0;
  glCreateVertexArrays(1, &vao);
  GLuint buffers[4] = {};
  glCreateBuffers(4, buffers);
  const std::size_t samples = std::size_t(kWidth) * kHeight * 4;
  glNamedBufferData(buffers[3], samples * 4, nullptr, GL_DYNAMIC_COPY);
  for (int b = 0; b < 4; ++b) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, b, buffers[b]);

  std::printf(
      "| points | disks | raster ms | non-instanced ms | front end ms | non-instanced front end ms "
      "| compute ms | compute / raster | raster samples | compute samples |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::size_t n : sizes) {
    // Area-uniform points on the torus, axis z (face on to the eye on +z).
    std::vector<float> pos, nrm;
    pos.reserve(3 * n), nrm.reserve(3 * n);
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    auto uniform = [&] {
      state ^= state << 13, state ^= state >> 7, state ^= state << 17;
      return double(state >> 11) * (1.0 / 9007199254740992.0);
    };
    while (pos.size() < 3 * n) {
      const double u = 2 * kPi * uniform(), v = 2 * kPi * uniform();
      if (uniform() * (kR + kTube) > kR + kTube * std::cos(v)) continue;
      const double nx = std::cos(v) * std::cos(u), ny = std::cos(v) * std::sin(u), nz = std::sin(v);
      pos.insert(pos.end(), {float(kR * std::cos(u) + kTube * nx),
                             float(kR * std::sin(u) + kTube * ny), float(kTube * nz)});
      nrm.insert(nrm.end(), {float(nx), float(ny), float(nz)});
    }
    const float radius = float(std::sqrt(4 * kPi * kPi * kR * kTube / double(n)));
    glNamedBufferData(buffers[0], pos.size() * 4, pos.data(), GL_STATIC_DRAW);
    glNamedBufferData(buffers[1], nrm.size() * 4, nrm.data(), GL_STATIC_DRAW);
    const float scale = float(kHeight / (2 * (kR + kTube) * 1.05));
    for (const GLuint p : {raster_program, compute_program}) {
      glProgramUniform1f(p, glGetUniformLocation(p, "scale"), scale);
      glProgramUniform2f(p, glGetUniformLocation(p, "offset"), kWidth / 2.f, kHeight / 2.f);
      glProgramUniform1f(p, glGetUniformLocation(p, "radius"), radius);
    }
    glProgramUniform2fv(compute_program, glGetUniformLocation(compute_program, "sample_at"), 4,
                        sample_at);

    for (const bool front_only : {false, true}) {
      std::vector<std::uint32_t> members;
      for (std::uint32_t i = 0; i < n; ++i)
        if (!front_only || nrm[3 * i + 2] > 0) members.push_back(i);
      const auto count = static_cast<GLsizei>(members.size());
      glNamedBufferData(buffers[2], members.size() * 4, members.data(), GL_STATIC_DRAW);

      glBindFramebuffer(GL_FRAMEBUFFER, fbo);
      glViewport(0, 0, kWidth, kHeight);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      glEnable(GL_MULTISAMPLE);
      GLuint query = 0;
      glGenQueries(1, &query);
      const double raster_ms = timed(frames, [&] {
        glClear(GL_DEPTH_BUFFER_BIT);
        glUseProgram(raster_program);
        glBindVertexArray(vao);
        glDrawArraysInstanced(GL_TRIANGLES, 0, 3, count);
      });
      glProgramUniform1i(raster_program, glGetUniformLocation(raster_program, "collapse"), 1);
      const double front_ms = timed(frames, [&] {
        glClear(GL_DEPTH_BUFFER_BIT);
        glDrawArraysInstanced(GL_TRIANGLES, 0, 3, count);
      });
      glProgramUniform1i(raster_program, glGetUniformLocation(raster_program, "flat_draw"), 1);
      const double flat_front_ms = timed(frames, [&] {
        glClear(GL_DEPTH_BUFFER_BIT);
        glDrawArrays(GL_TRIANGLES, 0, 3 * count);
      });
      glProgramUniform1i(raster_program, glGetUniformLocation(raster_program, "collapse"), 0);
      const double flat_ms = timed(frames, [&] {
        glClear(GL_DEPTH_BUFFER_BIT);
        glDrawArrays(GL_TRIANGLES, 0, 3 * count);
      });
      glProgramUniform1i(raster_program, glGetUniformLocation(raster_program, "flat_draw"), 0);
      glClear(GL_DEPTH_BUFFER_BIT);
      glDrawArraysInstanced(GL_TRIANGLES, 0, 3, count);
      glUseProgram(far_program);
      glDepthMask(GL_FALSE);
      glBeginQuery(GL_SAMPLES_PASSED, query);
      glDrawArrays(GL_TRIANGLES, 0, 3);
      glEndQuery(GL_SAMPLES_PASSED);
      glDepthMask(GL_TRUE);
      GLuint uncovered = 0;
      glGetQueryObjectuiv(query, GL_QUERY_RESULT, &uncovered);
      glDeleteQueries(1, &query);
      const long raster_covered = long(samples) - long(uncovered);

      glUseProgram(compute_program);
      glProgramUniform1ui(compute_program, glGetUniformLocation(compute_program, "count"),
                          GLuint(count));
      const GLuint clear = 0xFFFFFFFFu;
      const double compute_ms = timed(frames, [&] {
        glClearNamedBufferData(buffers[3], GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &clear);
        glDispatchCompute(GLuint((count + 63) / 64), 1, 1);
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
      });
      std::vector<std::uint32_t> depth(samples);
      glGetNamedBufferSubData(buffers[3], 0, samples * 4, depth.data());
      const auto covered = std::count_if(depth.begin(), depth.end(),
                                         [](std::uint32_t d) { return d != 0xFFFFFFFFu; });
      std::printf("| %zu%s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %ld | %ld |\n", n,
                  front_only ? " front-facing" : "", int(count), raster_ms, flat_ms, front_ms,
                  flat_front_ms, compute_ms, compute_ms / raster_ms, raster_covered, long(covered));
      std::fflush(stdout);
    }
  }
  eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display, context);
  eglTerminate(display);
}
