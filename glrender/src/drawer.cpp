// The Drawer (drawer.h): the disk, face, edge and mask programs built from shaders/, each
// frame's uploads, the multisampled framebuffers, and draw()'s steps.
#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <sstream>

#include "drawer.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/limits.h"
#include "fabrica/illustrate/mesh.h"
#include "fabrica_shaders.h"

namespace fabrica::gl {
namespace {

using namespace shaders;  // the GLSL sources, from shaders/ (embed_shaders.cmake)

// What every disk program shares: the per-disk attributes (Disk's fields) and the outputs. The
// layers are written only where the framebuffer has them: which pass covers the sample, the
// eye depth in mm as float bits, and the object.
// kVertexHead: shaders/vertex_head.glsl

// The disk programs' accessors of a disk's centre, normal, radius and colour, made or not (after
// kSrgb).
// kUnmade: shaders/unmade.glsl

// The sRGB transfer functions, as illustrate's.
// kSrgb: shaders/srgb.glsl

// kFragmentHead: shaders/fragment_head.glsl

// kVertex: shaders/vertex.glsl

// kFragment: shaders/fragment.glsl

// Silhouette disks: the disk's projected ellipse widened by `width` pixels, so that a disk seen
// edge-on still draws a line. The quad is laid out in screen space along the widened ellipse's
// axes, shaded once a pixel: its covered samples take the depth found for the pixel's centre.
// On the disk, that of the disk plane where the centre's ray meets it; in the widening outside
// the disk, that of the rim point the pen is on, or of the disk's point nearest the eye where
// the ellipse is thinner than the pen (as it is for a silhouette nearly edge-on, so the
// samples' depths would be the same there). Where a pen passes behind the edge of a nearer
// surface, a covered sample can take a depth up to half a pixel's slope off its own: the
// farthest of the samples' instead hid too much of the pens' own rims (sphere ink IoU against
// Cycles 0.951 -> 0.944).
// kSilhouetteVertex: shaders/silhouette_vertex.glsl

// kSilhouetteFragment: shaders/silhouette_fragment.glsl

// Polygon-style faces (the 2006 paper's first pass): per vertex the position, the diffuse term L
// and the noise's tone; the colour is the entry of the object's shading scale nearest the
// interpolated L, its linear value times the interpolated tone.
// kFaceVertex: shaders/face_vertex.glsl

// The surface a point layer's disks are clipped to (ViewDisks::clip), into the stencil: where
// its triangles face the eye by their vertices' normals, interpolated as the contour's n . v is
// (contours.h), so that the clip's edge is the contour's line, not the crinkled triangles' own.
// kMaskVertex: shaders/mask_vertex.glsl

// kMaskFragment: shaders/mask_fragment.glsl

// kFaceFragment: shaders/face_fragment.glsl

// Polygon-style silhouettes (the paper's second pass): the back faces' edges as lines, drawn
// with LEQUAL over the front faces' depth, so that only the edges on the outline show. Each edge
// of a back-facing triangle becomes a screen-space quad `half_width` pixels to each side of it
// (and past its ends), at the depth of the edge itself: its outer half shows beyond the outline.
// kEdgeVertex: shaders/edge_vertex.glsl

// kEdgeGeometry: shaders/edge_geometry.glsl

// kEdgeFragment: shaders/edge_fragment.glsl

// A shader of `head` (its #version line and declarations), the sRGB functions, `extra` and
// `body`.
GLuint compile(GLenum type, const char* head, const char* body, const char* extra = "") {
  GLuint s = glCreateShader(type);
  // The #version line first: a head that is empty leaves it to the body. Then the sRGB
  // functions, and `extra`, which may call them.
  const bool versioned = std::strncmp(head, "#version", 8) == 0;
  const char* sources[] = {head, versioned ? kSrgb : "", extra, body};
  glShaderSource(s, 4, sources, nullptr);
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

// A program from a vertex shader (after `vertex_head`, which may be empty when the body has its
// own), an optional geometry shader and a fragment shader after kFragmentHead.
GLuint link(const char* vertex_head, const char* vertex, const char* fragment,
            const char* geometry = nullptr) {
  std::vector<GLuint> shaders = {
      compile(GL_VERTEX_SHADER, vertex_head, vertex, vertex_head == kVertexHead ? kUnmade : ""),
      compile(GL_FRAGMENT_SHADER, kFragmentHead, fragment)};
  if (geometry) shaders.push_back(compile(GL_GEOMETRY_SHADER, "", geometry));
  const GLuint program = glCreateProgram();
  for (GLuint sh : shaders) glAttachShader(program, sh);
  glLinkProgram(program);
  for (GLuint sh : shaders) glDeleteShader(sh);
  GLint linked = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &linked);
  if (!linked) {
    char log[2048] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    throw Error(FileLoc("glrender"), std::string("shader program does not link: ") + log);
  }
  return program;
}

// A shading scale's texture: kScaleEntries RGBA floats, read at the nearest entry.
GLuint scale_texture_1d() {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_1D, t);
  glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, kScaleEntries, 0, GL_RGBA, GL_FLOAT, nullptr);
  return t;
}

}  // namespace

Drawer::Drawer(int width, int height, bool layers)
    : width_(width), height_(height), attachments(layers ? kAttachments : 1) {
  make_framebuffers();
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
  {
    // The disk programs read unmade disks' points from four storage buffers, each bound a
    // range of at most the largest block (llvmpipe: 128 MiB, 11M points of 12 bytes), starting
    // on the alignment asked for: larger point sets are drawn in pieces of that many points.
    GLint blocks = 0, largest = 0, alignment = 0;
    glGetIntegerv(GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS, &blocks);
    glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &largest);
    glGetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &alignment);
    if (blocks < 4)
      throw Error(FileLoc("glrender"), "this OpenGL (" + renderer_name() +
                                           ") gives vertex shaders " + std::to_string(blocks) +
                                           " storage buffers; Fabrica's disks need 4");
    std::size_t bytes = static_cast<std::size_t>(std::max(largest, 1 << 20));
    // For the tests: a smaller block, so that a small point set is drawn in pieces.
    if (const char* e = std::getenv("FABRICA_GL_STORAGE_BYTES"))
      bytes = std::min<std::size_t>(bytes, std::max(std::strtoull(e, nullptr, 10), 4096ull));
    const std::size_t align = static_cast<std::size_t>(std::max(alignment, 1));
    piece_points = std::max(align, bytes / sizeof(glm::vec3) / align * align);
  }
  program = link(kVertexHead, kVertex, kFragment);
  view_proj_loc = glGetUniformLocation(program, "view_proj");
  view_loc = glGetUniformLocation(program, "view");
  bias_loc = glGetUniformLocation(program, "bias");
  eye_loc = glGetUniformLocation(program, "eye");
  forward_loc = glGetUniformLocation(program, "forward");
  perspective_loc = glGetUniformLocation(program, "perspective");
  silhouette = link(kVertexHead, kSilhouetteVertex, kSilhouetteFragment);
  faces = link("", kFaceVertex, kFaceFragment);
  edges = link("", kEdgeVertex, kEdgeFragment, kEdgeGeometry);
  mask = link("", kMaskVertex, kMaskFragment);
  for (const char* name : {"view_proj", "eye", "forward", "perspective"})
    mask_uniform.push_back(glGetUniformLocation(mask, name));
  for (const char* name : {"view_proj", "view", "scale", "object"})
    face_uniform.push_back(glGetUniformLocation(faces, name));
  for (const char* name : {"view_proj", "view", "viewport", "half_width", "colour", "object"})
    edge_uniform.push_back(glGetUniformLocation(edges, name));
  for (const char* name : {"view", "proj", "viewport", "width", "perspective"})
    silhouette_uniform.push_back(glGetUniformLocation(silhouette, name));
  {
    // The multisampled framebuffer's samples (4 asked for; an implementation may give more),
    // for the silhouette program's coverage.
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    GLint samples = 0;
    glGetIntegerv(GL_SAMPLES, &samples);
    if (samples < 1 || samples > 16)
      throw Error(FileLoc("glrender"), "the multisampled framebuffer has " +
                                           std::to_string(samples) + " samples (1 to 16 drawn)");
    GLfloat offsets[32] = {};
    for (GLint k = 0; k < samples; ++k) {
      glGetMultisamplefv(GL_SAMPLE_POSITION, static_cast<GLuint>(k), offsets + 2 * k);
      offsets[2 * k] -= 0.5f;
      offsets[2 * k + 1] -= 0.5f;
    }
    glUseProgram(silhouette);
    glUniform1i(glGetUniformLocation(silhouette, "samples"), samples);
    glUniform2fv(glGetUniformLocation(silhouette, "sample_offsets"), samples, offsets);
  }

  // One instance per disk: centre, normal, radius, colour, object, pass, from whichever buffer
  // is bound to binding 0 (one of the frame's uploads, see pooled()).
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glVertexAttribFormat(0, 3, GL_FLOAT, GL_FALSE, offsetof(Disk, centre));
  glVertexAttribFormat(1, 3, GL_FLOAT, GL_FALSE, offsetof(Disk, normal));
  glVertexAttribFormat(2, 1, GL_FLOAT, GL_FALSE, offsetof(Disk, radius));
  glVertexAttribFormat(3, 4, GL_FLOAT, GL_FALSE, offsetof(Disk, colour));
  glVertexAttribIFormat(4, 1, GL_INT, offsetof(Disk, object));
  glVertexAttribIFormat(5, 1, GL_UNSIGNED_BYTE, offsetof(Disk, pass));
  for (GLuint a = 0; a < 6; ++a) {
    glVertexAttribBinding(a, 0);
    glEnableVertexAttribArray(a);
  }
  glVertexBindingDivisor(0, 1);

  // Unmade disks: one instance a point of the draw's set, its index from binding 1; the other
  // attributes take constant values, the point's own are read from storage buffers (upload()).
  glGenVertexArrays(1, &point_vao);
  glBindVertexArray(point_vao);
  glVertexAttribIFormat(6, 1, GL_UNSIGNED_INT, 0);
  glVertexAttribBinding(6, 1);
  glVertexBindingDivisor(1, 1);
  glEnableVertexAttribArray(6);
  for (int k = 0; k < 2; ++k) {
    const GLuint prog = k == 0 ? program : silhouette;
    int n = 0;
    for (const char* name : {"unmade", "shift", "shade", "toned", "light", "scale", "diffuse",
                             "ambient", "alpha", "first_point"})
      unmade_uniform[k][n++] = glGetUniformLocation(prog, name);
  }
  point_scale_texture = scale_texture_1d();

  // Polygon style: per vertex position, diffuse term and tone, each in its own buffer.
  glGenVertexArrays(1, &mesh_vao);
  glBindVertexArray(mesh_vao);
  glGenBuffers(5, mesh_buffers);
  const GLint sizes[3] = {3, 1, 1};
  for (GLuint a = 0; a < 3; ++a) {
    glBindBuffer(GL_ARRAY_BUFFER, mesh_buffers[a]);
    glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(a);
  }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_buffers[3]);
  // A clip surface: positions from binding 0, normals from binding 1, triangles from the
  // element buffer bound with them.
  glGenVertexArrays(1, &mask_vao);
  glBindVertexArray(mask_vao);
  for (GLuint a = 0; a < 2; ++a) {
    glVertexAttribFormat(a, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexAttribBinding(a, a);
    glEnableVertexAttribArray(a);
  }
  glBindVertexArray(vao);
  scale_texture = scale_texture_1d();
}

void Drawer::draw_mask(const SampledSurface& s, const glm::mat4& view_proj, const Camera& camera) {
  const Mesh& m = s.mesh;
  if (m.triangles.empty() || s.normals.size() != m.vertices.size()) return;
  glUseProgram(mask);
  glUniformMatrix4fv(mask_uniform[0], 1, GL_FALSE, glm::value_ptr(view_proj));
  const glm::vec3 e(camera.eye), f(camera.forward());
  glUniform3fv(mask_uniform[1], 1, &e.x);
  glUniform3fv(mask_uniform[2], 1, &f.x);
  glUniform1i(mask_uniform[3], camera.projection == Projection::perspective);
  glBindVertexArray(mask_vao);
  glBindVertexBuffer(0, pooled(m.vertices.data(), m.vertices.size() * sizeof(glm::vec3)), 0,
                     sizeof(glm::vec3));
  glBindVertexBuffer(1, pooled(s.normals.data(), s.normals.size() * sizeof(glm::vec3)), 0,
                     sizeof(glm::vec3));
  const GLuint triangles = pooled(m.triangles.data(), m.triangles.size() * sizeof(m.triangles[0]));
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, triangles);
  // Its whole coverage, however near or far: depth neither tested, clipped nor written.
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_DEPTH_CLAMP);
  glDisable(GL_SAMPLE_SHADING);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  for (int n = 1; n < attachments; ++n) glColorMaski(n, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * m.triangles.size()), GL_UNSIGNED_INT,
                 nullptr);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  for (int n = 1; n < attachments; ++n) glColorMaski(n, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glEnable(GL_SAMPLE_SHADING);
  glDisable(GL_DEPTH_CLAMP);
  glEnable(GL_DEPTH_TEST);
  glBindVertexArray(vao);
}

GLuint Drawer::pooled(const void* data, std::size_t bytes) {
  // Each upload of the frame its own buffer, kept from frame to frame and refilled in place
  // when the data fit: fresh pages for every frame's disks cost more than copying them.
  if (uploads == disk_buffers.size()) {
    disk_buffers.push_back({});
    glGenBuffers(1, &disk_buffers.back().name);
  }
  DiskBuffer& b = disk_buffers[uploads++];
  glBindBuffer(GL_ARRAY_BUFFER, b.name);
  if (bytes > b.capacity || bytes < b.capacity / 4) {
    b.capacity = bytes + bytes / 8;
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.capacity), nullptr, GL_DYNAMIC_DRAW);
  }
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes), data);
  return b.name;
}

void Drawer::upload(const PointDisks& u) {
  const PointSet& pts = *u.points;
  const std::size_t n = pts.size();
  const PointClasses& c = u.classes;
  if (c.set.size() != n || (!c.halftone.empty() && c.halftone.size() != n) ||
      (!c.tone.empty() && c.tone.size() != n))
    throw Error(FileLoc("glrender"), "a layer's sets are not of its " + std::to_string(n) +
                                         " points (were the points changed after classifying?)");
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw Error(FileLoc("glrender"), "an object of " + std::to_string(n) +
                                         " points is more than one draw can index (2^32 - 1)");
  // The members of each draw's set, by index: occluders (with or without halftone), silhouettes,
  // halftone.
  for (auto& m : members) m.clear();
  members[0].reserve(c.occluders);
  members[1].reserve(c.silhouettes);
  members[2].reserve(c.halftones);
  for (std::uint32_t q = 0; q < n; ++q) switch (c.set[q]) {
      case PointClasses::occluder_halftone:
        members[2].push_back(q);
        [[fallthrough]];
      case PointClasses::occluder:
        members[0].push_back(q);
        break;
      case PointClasses::silhouette:
        members[1].push_back(q);
        break;
      default:
        break;
    }
  for (int k = 0; k < 3; ++k)
    member_buffers[k] = pooled(members[k].data(), members[k].size() * sizeof(std::uint32_t));
  // Positions, normals, halftone radii and tones (as float); where there are no radii or tones,
  // the positions stand in, never read.
  point_count = n;
  point_storage[0] = pooled(pts.positions.data(), n * sizeof(glm::vec3));
  point_storage[1] = pooled(pts.normals.data(), n * sizeof(glm::vec3));
  point_storage[2] =
      c.halftone.empty() ? point_storage[0] : pooled(c.halftone.data(), n * sizeof(float));
  tones.assign(c.tone.begin(), c.tone.end());
  point_storage[3] = tones.empty() ? point_storage[0] : pooled(tones.data(), n * sizeof(float));
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_1D, point_scale_texture);
  const glm::vec4 none(1.0f);
  glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, std::max<GLsizei>(1, GLsizei(u.scale.size())), 0,
               GL_RGBA, GL_FLOAT, u.scale.empty() ? &none : u.scale.data());
  glActiveTexture(GL_TEXTURE0);
}

void Drawer::draw_members(int set, GLenum mode, GLsizei vertices, GLint first_uniform) {
  const std::vector<std::uint32_t>& m = members[set];
  glBindVertexBuffer(1, member_buffers[set], 0, sizeof(std::uint32_t));
  // Piece by piece of the points, each a range of every storage buffer; the members are in
  // order, so a piece's are a run of them, drawn from its first by the base instance.
  const std::size_t stride[4] = {sizeof(glm::vec3), sizeof(glm::vec3), sizeof(float),
                                 sizeof(float)};
  for (std::size_t first = 0; first < point_count; first += piece_points) {
    const std::size_t count = std::min(piece_points, point_count - first);
    const auto lo = std::lower_bound(m.begin(), m.end(), first);
    const auto hi = std::lower_bound(lo, m.end(), first + count);
    if (lo == hi) continue;
    for (GLuint b = 0; b < 4; ++b) {
      // A stand-in buffer (the positions) is bound at the positions' range.
      const std::size_t bytes = point_storage[b] == point_storage[0] ? stride[0] : stride[b];
      glBindBufferRange(GL_SHADER_STORAGE_BUFFER, b, point_storage[b],
                        static_cast<GLintptr>(first * bytes),
                        static_cast<GLsizeiptr>(count * bytes));
    }
    glUniform1ui(first_uniform, static_cast<GLuint>(first));
    glDrawArraysInstancedBaseInstance(mode, 0, vertices, static_cast<GLsizei>(hi - lo),
                                      static_cast<GLuint>(lo - m.begin()));
  }
}

void Drawer::upload(const Polygons& g) {
  glBindVertexArray(mesh_vao);  // also when uploaded: a disk pass may have bound its own since
  if (uploaded == &g) return;
  auto fill = [](GLenum target, GLuint b, std::size_t bytes, const void* data) {
    glBindBuffer(target, b);
    glBufferData(target, static_cast<GLsizeiptr>(bytes), data, GL_STREAM_DRAW);
  };
  fill(GL_ARRAY_BUFFER, mesh_buffers[0], g.positions.size() * sizeof(glm::vec3),
       g.positions.data());
  fill(GL_ARRAY_BUFFER, mesh_buffers[1], g.diffuse.size() * sizeof(float), g.diffuse.data());
  fill(GL_ARRAY_BUFFER, mesh_buffers[2], g.tone.size() * sizeof(float), g.tone.data());
  fill(GL_ELEMENT_ARRAY_BUFFER, mesh_buffers[3], g.triangles.size() * sizeof(g.triangles[0]),
       g.triangles.data());
  fill(GL_ELEMENT_ARRAY_BUFFER, mesh_buffers[4], g.adjacency.size() * sizeof(g.adjacency[0]),
       g.adjacency.data());
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_buffers[3]);  // the VAO's own: the triangles
  glBindTexture(GL_TEXTURE_1D, scale_texture);
  if (static_cast<int>(g.scale.size()) == kScaleEntries)
    glTexSubImage1D(GL_TEXTURE_1D, 0, 0, kScaleEntries, GL_RGBA, GL_FLOAT, g.scale.data());
  uploaded = &g;
}

void Drawer::draw_faces(const Polygons& g, int object) {
  upload(g);
  // Triangles are anti-aliased by the multisampling itself: one shading a pixel, not a sample
  // (the disks need a sample each, for their round edges cut in the shader).
  glDisable(GL_SAMPLE_SHADING);
  glUseProgram(faces);
  glUniform1i(face_uniform[3], object);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_1D, scale_texture);
  glUniform1i(face_uniform[2], 0);
  glEnable(GL_CULL_FACE);  // the first pass: front faces (counter-clockwise) only
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * g.triangles.size()), GL_UNSIGNED_INT,
                 nullptr);
  glDisable(GL_CULL_FACE);
  glEnable(GL_SAMPLE_SHADING);
}

void Drawer::draw_edges(const Polygons& g, int object, float width) {
  if (g.adjacency.empty()) return;  // silhouette.draw = false
  upload(g);
  glDisable(GL_SAMPLE_SHADING);
  glUseProgram(edges);
  glUniform1f(edge_uniform[3], width);
  glUniform4fv(edge_uniform[4], 1, &g.silhouette_colour.r);
  glUniform1i(edge_uniform[5], object);
  // The triangles with their neighbours (Polygons::adjacency), from their own index buffer.
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_buffers[4]);
  glDrawElements(GL_TRIANGLES_ADJACENCY, static_cast<GLsizei>(6 * g.adjacency.size()),
                 GL_UNSIGNED_INT, nullptr);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_buffers[3]);
  glEnable(GL_SAMPLE_SHADING);
}

Drawer::~Drawer() {
  free_framebuffers();
  glDeleteProgram(program);
  glDeleteProgram(silhouette);
  for (const DiskBuffer& b : disk_buffers) glDeleteBuffers(1, &b.name);
  glDeleteVertexArrays(1, &vao);
  glDeleteVertexArrays(1, &point_vao);
  glDeleteTextures(1, &point_scale_texture);
  glDeleteProgram(faces);
  glDeleteProgram(edges);
  glDeleteProgram(mask);
  glDeleteVertexArrays(1, &mask_vao);
  glDeleteBuffers(5, mesh_buffers);
  glDeleteVertexArrays(1, &mesh_vao);
  glDeleteTextures(1, &scale_texture);
}

void Drawer::free_framebuffers() {
  glDeleteFramebuffers(1, &msaa_fbo);
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(kAttachments, msaa_colour);
  glDeleteRenderbuffers(kAttachments, colour);
  glDeleteRenderbuffers(1, &msaa_depth);
  msaa_fbo = fbo = msaa_depth = 0;
  std::fill(msaa_colour, msaa_colour + kAttachments, 0u);
  std::fill(colour, colour + kAttachments, 0u);
}

void Drawer::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  free_framebuffers();
  width_ = width;
  height_ = height;
  make_framebuffers();
}

void Drawer::make_framebuffers() {
  // 4x multisampled colour and depth, resolved into plain buffers to read back; with layers,
  // also pass coverage (averaged over the samples), and eye depth and object id (one sample).
  static const GLenum formats[kAttachments] = {GL_RGBA8, GL_RGBA8, GL_R32UI, GL_R32UI};
  glGenFramebuffers(1, &msaa_fbo);
  glGenFramebuffers(1, &fbo);
  for (int n = 0; n < attachments; ++n) {
    glGenRenderbuffers(1, &msaa_colour[n]);
    glBindRenderbuffer(GL_RENDERBUFFER, msaa_colour[n]);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, formats[n], width_, height_);
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + n, GL_RENDERBUFFER,
                              msaa_colour[n]);
    glGenRenderbuffers(1, &colour[n]);
    glBindRenderbuffer(GL_RENDERBUFFER, colour[n]);
    glRenderbufferStorage(GL_RENDERBUFFER, formats[n], width_, height_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + n, GL_RENDERBUFFER, colour[n]);
  }
  glGenRenderbuffers(1, &msaa_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
  // Depth, and a stencil for the translucent layers' blend-once (see draw()).
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_DEPTH32F_STENCIL8, width_, height_);
  glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                            msaa_depth);
  const GLenum buffers[kAttachments] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                        GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
  glDrawBuffers(attachments, buffers);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error(FileLoc("glrender"), "multisampled framebuffer incomplete");
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error(FileLoc("glrender"), "resolve framebuffer incomplete");
}

constexpr GLint kNoStencil = 0;
// A translucent point layer's clip bit in the stencil (draw_mask()); the bits below it count its
// blends. Opaque layers' clips take the values 1 to 255 instead.
constexpr GLint kInsideClip = 0x80;

namespace {

// The nearest and farthest eye depth of anything the layers draw: their disks (an unmade
// layer's from its points and radii), contours and polygon vertices.
void depth_range(const std::vector<ViewDisks>& layers, const Camera& camera, double& lo,
                 double& hi) {
  lo = std::numeric_limits<double>::infinity(), hi = 0;
  const glm::dvec3 f = camera.forward();
  for (const auto& l : layers)
    for (const auto* set : {&l.occluders, &l.silhouettes, &l.halftone, &l.polygons.contour})
      for (const Disk& d : *set) {
        const double z = glm::dot(glm::dvec3(d.centre) - camera.eye, f);
        lo = std::min(lo, z - d.radius);
        hi = std::max(hi, z + d.radius);
      }
  for (const auto& l : layers) {
    const PointDisks& u = l.unmade;
    if (u.empty()) continue;
    const std::vector<std::uint8_t>& set = u.classes.set;
    const double reach = std::abs(u.shift) + std::max(u.occluder_radius, u.silhouette_radius);
    for (std::size_t q = 0; q < set.size(); ++q) {
      if (set[q] == PointClasses::hidden) continue;
      // A halftone dot's corners also move u.bias toward the eye, and its centre up to three
      // radii (halftone_dot()).
      const double r =
          set[q] == PointClasses::occluder_halftone
              ? std::max(reach, double(std::abs(u.shift) + u.bias + 4 * u.classes.halftone[q]))
              : reach;
      const double z = glm::dot(glm::dvec3(u.points->positions[q]) - camera.eye, f);
      lo = std::min(lo, z - r);
      hi = std::max(hi, z + r);
    }
  }
  for (const auto& l : layers)
    for (const glm::vec3& p : l.polygons.positions) {
      const double z = glm::dot(glm::dvec3(p) - camera.eye, f);
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
}

}  // namespace

Drawer::FrameView Drawer::frame_view(const std::vector<ViewDisks>& layers, const Camera& camera,
                                     const Region& region) const {
  const double aspect = double(region.full_width) / region.full_height;
  // Near and far planes from the disks themselves, so depth precision goes where they are.
  double lo = 0, hi = 0;
  depth_range(layers, camera, lo, hi);
  if (!(hi > 0)) lo = 1, hi = 2;
  const double near = std::max(lo * 0.98, hi * 1e-4), far = hi * 1.02;
  glm::dmat4 proj;
  if (camera.projection == Projection::perspective) {
    proj = glm::perspective(glm::radians(camera.fov_deg), aspect, near, far);
  } else {
    const double h = 0.5 * camera.height_mm;
    proj = glm::ortho(-h * aspect, h * aspect, -h, h, std::max(0.0, lo - 1.0), hi + 1.0);
  }
  // A tile: the whole image's viewport, moved so that the tile's pixels land in the framebuffer.
  // An integer shift rasterises exactly as one large framebuffer would. Beyond the largest
  // viewport, the tile's part of the frustum is scaled to fill the clip square instead (equal
  // up to rounding on the disks' edges).
  FrameView v;
  const int gl_y = region.full_height - region.y - height_;  // OpenGL rows run up
  v.vw = width_;
  v.vh = height_;
  if (region.full_width <= max_viewport[0] && region.full_height <= max_viewport[1]) {
    v.vx = -region.x;
    v.vy = -gl_y;
    v.vw = region.full_width;
    v.vh = region.full_height;
  } else {
    const double sx = double(region.full_width) / width_, sy = double(region.full_height) / height_;
    glm::dmat4 tile(1.0);
    tile[0][0] = sx;
    tile[1][1] = sy;
    tile[3][0] = -(2.0 * region.x + width_ - region.full_width) / width_;
    tile[3][1] = -(2.0 * gl_y + height_ - region.full_height) / height_;
    proj = tile * proj;
  }
  v.view_proj = glm::mat4(proj * camera.view_matrix());
  v.view = glm::mat4(camera.view_matrix());
  v.projection = glm::mat4(proj);
  v.pen_scale = float(region.pen_scale);
  return v;
}

void Drawer::begin(const FrameView& v, const Camera& camera, const glm::vec4& background) {
  glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
  glDisable(GL_BLEND);  // a window's panel may have left these on
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_CULL_FACE);
  glDepthMask(GL_TRUE);
  glViewport(v.vx, v.vy, v.vw, v.vh);
  glClearBufferfv(GL_COLOR, 0, &background.r);
  if (attachments > 1) {
    const GLfloat none[4] = {0, 0, 0, 0};
    const GLfloat infinity = std::numeric_limits<float>::infinity();
    GLuint far_bits = 0, nothing = 0;
    std::memcpy(&far_bits, &infinity, sizeof far_bits);
    glClearBufferfv(GL_COLOR, 1, none);
    glClearBufferuiv(GL_COLOR, 2, &far_bits);
    glClearBufferuiv(GL_COLOR, 3, &nothing);
  }
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_MULTISAMPLE);
  glEnable(GL_SAMPLE_SHADING);
  glMinSampleShading(1.0f);
  glUseProgram(program);
  glUniformMatrix4fv(view_proj_loc, 1, GL_FALSE, glm::value_ptr(v.view_proj));
  glUniformMatrix4fv(view_loc, 1, GL_FALSE, glm::value_ptr(v.view));
  {
    const glm::vec3 e(camera.eye), f(camera.forward());
    glUniform3fv(eye_loc, 1, &e.x);
    glUniform3fv(forward_loc, 1, &f.x);
    glUniform1i(perspective_loc, camera.projection == Projection::perspective);
    glUniform1f(bias_loc, 0.0f);
  }
  glBindVertexArray(vao);
  uploads = 0;
  const auto& su = silhouette_uniform;
  glUseProgram(silhouette);
  glUniformMatrix4fv(su[0], 1, GL_FALSE, glm::value_ptr(v.view));
  glUniformMatrix4fv(su[1], 1, GL_FALSE, glm::value_ptr(v.projection));
  glUniform2f(su[2], float(v.vw), float(v.vh));
  glUniform1i(su[4], camera.projection == Projection::perspective);
  uploaded = nullptr;
  glUseProgram(faces);
  glUniformMatrix4fv(face_uniform[0], 1, GL_FALSE, glm::value_ptr(v.view_proj));
  glUniformMatrix4fv(face_uniform[1], 1, GL_FALSE, glm::value_ptr(v.view));
  glUseProgram(edges);
  glUniformMatrix4fv(edge_uniform[0], 1, GL_FALSE, glm::value_ptr(v.view_proj));
  glUniformMatrix4fv(edge_uniform[1], 1, GL_FALSE, glm::value_ptr(v.view));
  glUniform2f(edge_uniform[2], float(v.vw), float(v.vh));
}

void Drawer::colour_mask(GLboolean on) {
  glColorMask(on, on, on, on);
  for (int n = 1; n < attachments; ++n) glColorMaski(n, on, on, on, on);
}

void Drawer::draw_pass(const ViewDisks& l, Pass which, GLenum depth_func,
                       const std::vector<Disk>* made) {
  const PointDisks& u = l.unmade;
  const bool outline = which == Pass::silhouette;
  const std::vector<Disk>& disks = made                      ? *made
                                   : outline                 ? l.silhouettes
                                   : which == Pass::halftone ? l.halftone
                                                             : l.occluders;
  const std::size_t count = made                      ? made->size()
                            : outline                 ? l.silhouette_count()
                            : which == Pass::halftone ? l.halftone_count()
                                                      : l.occluder_count();
  if (count == 0) return;
  glDepthFunc(depth_func);
  glUseProgram(outline ? silhouette : program);
  // Occluder and halftone disks shade each sample (their round edge is cut in the shader);
  // silhouettes once a pixel, which finds the samples its pen covers.
  if (outline)
    glDisable(GL_SAMPLE_SHADING);
  else
    glEnable(GL_SAMPLE_SHADING);
  const GLint* uu = unmade_uniform[outline ? 1 : 0];
  // Occluder and halftone disks: one triangle; silhouettes: a quad along the ellipse's axes
  // (their pen reaches the corners of its bounding rectangle where the ellipse is thin).
  const GLenum mode = outline ? GL_TRIANGLE_STRIP : GL_TRIANGLES;
  const GLsizei vertices = outline ? 4 : 3;
  // Contour silhouettes are made disks beside unmade occluders (DiskParams::contours).
  if (made || u.empty() || (outline && !l.silhouettes.empty())) {
    glUniform1i(uu[0], 0);
    glUniform1f(uu[1], 0.0f);
    glUniform1i(uu[2], 0);
    if (!outline) glUniform1f(bias_loc, 0.0f);  // a made disk's centre has it
    glBindVertexArray(vao);
    glBindVertexBuffer(0, pooled(disks.data(), disks.size() * sizeof(Disk)), 0, sizeof(Disk));
    glDrawArraysInstanced(mode, 0, vertices, static_cast<GLsizei>(count));
    return;
  }
  // One instance a member of the set; what a made disk holds of its own is the same for all of
  // a set's but the point's own, which the shader reads.
  glBindVertexArray(point_vao);
  glUniform1i(uu[0], which == Pass::halftone ? 2 : 1);
  glUniform1f(uu[1], which == Pass::occluder ? 0.0f : u.shift);
  if (!outline) glUniform1f(bias_loc, which == Pass::halftone ? u.bias : 0.0f);
  glUniform1i(uu[2], which == Pass::occluder ? 1 + static_cast<int>(u.shading) : 0);
  glUniform1i(uu[3], !u.classes.tone.empty());
  glUniform3fv(uu[4], 1, &u.light.x);
  glUniform1i(uu[5], 1);
  glUniform3fv(uu[6], 1, &u.diffuse.x);
  glUniform1f(uu[7], u.ambient);
  glUniform1f(uu[8], u.alpha);
  glVertexAttrib1f(2, outline ? u.silhouette_radius : u.occluder_radius);
  const glm::vec4& c = outline ? u.silhouette_colour : u.halftone_colour;
  glVertexAttrib4f(3, c.r, c.g, c.b, c.a);
  glVertexAttribI1i(4, u.object);
  glVertexAttribI1ui(5, static_cast<GLuint>(which));
  draw_members(which == Pass::occluder ? 0 : outline ? 1 : 2, mode, vertices, uu[9]);
}

void Drawer::draw_polygon_layer(const ViewDisks& l, float pen_scale) {
  // The 2006 paper's two passes: front faces shaded, then the back faces' edges with LEQUAL;
  // the halftone disks over them. Translucent: the faces' depth first, then their colour where
  // they are the nearest surface, blended.
  const Polygons& g = l.polygons;
  const bool blend = translucent(l);
  if (blend) {
    colour_mask(GL_FALSE);
    glDepthFunc(GL_LESS);
    draw_faces(g, g.object);
    colour_mask(GL_TRUE);
    glEnablei(GL_BLEND, 0);
    glBlendFuncSeparatei(0, GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  }
  glDepthFunc(blend ? GL_LEQUAL : GL_LESS);
  draw_faces(g, g.object);
  glDepthFunc(GL_LEQUAL);
  draw_edges(g, g.object, l.silhouette_width * pen_scale);
  if (!g.contour.empty()) {
    glUseProgram(silhouette);
    glUniform1f(silhouette_uniform[3], l.silhouette_width * pen_scale);
    draw_pass(l, Pass::silhouette, GL_LEQUAL, &g.contour);
  }
  draw_pass(l, Pass::halftone, GL_LEQUAL);
  if (blend) glDisablei(GL_BLEND, 0);
}

void Drawer::draw_point_layer(const ViewDisks& l, const FrameView& v, const Camera& camera,
                              int& clip_id) {
  glUseProgram(silhouette);
  glUniform1f(silhouette_uniform[3], l.silhouette_width * v.pen_scale);
  if (!l.unmade.empty()) upload(l.unmade);
  // Occluder and halftone disks only where the layer's surface faces the eye (ViewDisks::clip,
  // draw_mask()); its silhouettes, the contour's pen, reach past it. An opaque layer's clip is
  // its own stencil value (1 to 255, the stencil cleared once when they run out); a translucent
  // one's is the kInsideClip bit over its blend count.
  const bool clip = l.clip != nullptr;
  const bool blend = translucent(l);
  GLint inside = kInsideClip;
  if (blend || (clip && clip_id == 0)) {
    glStencilMask(0xff);
    glClearBufferiv(GL_STENCIL, 0, &kNoStencil);
    clip_id = blend ? 0 : 1;
  }
  if (clip) {
    if (!blend) inside = clip_id++;
    if (clip_id > 255) clip_id = 0;
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, inside, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    draw_mask(*l.clip, v.view_proj, camera);
  }
  auto clipped = [&](bool on) {
    if (!clip || !on) {
      glDisable(GL_STENCIL_TEST);
      return;
    }
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, inside, blend ? kInsideClip : 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  };
  if (!blend) {
    clipped(true);
    draw_pass(l, Pass::occluder, GL_LESS);
    // The surface under the disks, in their colours, after them: behind them, it is drawn only
    // in their gaps (the depth test rejects the rest before shading).
    if (!l.underlay.empty()) {
      glDisable(GL_STENCIL_TEST);
      glDepthFunc(GL_LESS);
      draw_faces(l.underlay, l.underlay.object);
      glBindVertexArray(vao);
    }
    clipped(false);
    draw_pass(l, Pass::silhouette, GL_LEQUAL);
    clipped(true);
    draw_pass(l, Pass::halftone, GL_LEQUAL);
    clipped(false);
    return;
  }
  // A translucent object shows its nearest surface once per sample: the occluders' depth first,
  // then their colour where they are that nearest surface (LEQUAL), blended over what is behind;
  // its silhouettes and halftone after, with LEQUAL, so no hidden line of its own shows through
  // it. Blending is on the colour only; the layers keep the nearest sample's.
  colour_mask(GL_FALSE);
  clipped(true);
  draw_pass(l, Pass::occluder, GL_LESS);
  colour_mask(GL_TRUE);
  glEnablei(GL_BLEND, 0);
  glBlendFuncSeparatei(0, GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  // Once a sample: where overlapping disks of the surface tie with the nearest depth (facing
  // the eye, their planes meet within the depth's precision), only the first blends. Without
  // this a translucent sphere showed a darker ring round its middle, blended twice or more.
  // The stencil's low bits count the blends, from 0 (inside the clip: kInsideClip).
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_EQUAL, clip ? kInsideClip : 0, 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_INCR);
  draw_pass(l, Pass::occluder, GL_LEQUAL);
  clipped(false);
  draw_pass(l, Pass::silhouette, GL_LEQUAL);
  clipped(true);
  draw_pass(l, Pass::halftone, GL_LEQUAL);
  clipped(false);
  glDisablei(GL_BLEND, 0);
}

void Drawer::resolve_samples() {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
  for (int n = 0; n < attachments; ++n) {
    glReadBuffer(GL_COLOR_ATTACHMENT0 + n);
    const GLenum only[kAttachments] = {GL_NONE, GL_NONE, GL_NONE, GL_NONE};
    GLenum draw[kAttachments];
    std::copy(only, only + kAttachments, draw);
    draw[n] = GL_COLOR_ATTACHMENT0 + n;
    glDrawBuffers(n + 1, draw);
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
  }
}

void Drawer::draw(const std::vector<ViewDisks>& layers, const Camera& camera,
                  const glm::vec4& background, const Region& region_in) {
  Region region = region_in;
  if (region.full_width <= 0 || region.full_height <= 0) region = {0, 0, width_, height_};
  const FrameView v = frame_view(layers, camera, region);
  begin(v, camera, background);
  int clip_id = 0;  // the next opaque clip's stencil value; 0: the stencil needs clearing
  for (const auto& l : layers) {
    if (!l.polygons.empty())
      draw_polygon_layer(l, v.pen_scale);
    else
      draw_point_layer(l, v, camera, clip_id);
  }
  resolve_samples();
}

Image Drawer::read() const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  Image image;
  image.width = width_;
  image.height = height_;
  image.renderer = renderer_name();
  const std::size_t pixels = static_cast<std::size_t>(width_) * height_;
  // OpenGL's rows run bottom-up; images top-down.
  auto read = [&](int n, GLenum format, GLenum type, auto& v, std::size_t per_pixel) {
    v.resize(pixels * per_pixel);
    glReadBuffer(GL_COLOR_ATTACHMENT0 + n);
    glReadPixels(0, 0, width_, height_, format, type, v.data());
    const std::size_t row = static_cast<std::size_t>(width_) * per_pixel;
    for (int y = 0; y < height_ / 2; ++y)
      std::swap_ranges(v.begin() + y * row, v.begin() + (y + 1) * row,
                       v.begin() + (height_ - 1 - y) * row);
  };
  read(0, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba, 4);
  if (attachments > 1) {
    std::vector<std::uint32_t> bits;
    read(1, GL_RGBA, GL_UNSIGNED_BYTE, image.coverage, 4);
    read(2, GL_RED_INTEGER, GL_UNSIGNED_INT, bits, 1);
    read(3, GL_RED_INTEGER, GL_UNSIGNED_INT, image.object, 1);
    image.depth.resize(pixels);
    std::memcpy(image.depth.data(), bits.data(), pixels * sizeof(float));
  }
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    throw Error(FileLoc("glrender"), "OpenGL error 0x" + std::to_string(e) + " while drawing");
  return image;
}

std::string renderer_name() {
  const GLubyte* r = glGetString(GL_RENDERER);
  return r ? reinterpret_cast<const char*>(r) : "unknown";
}

}  // namespace fabrica::gl
