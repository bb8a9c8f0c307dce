#pragma once
// The disk drawing shared by the offscreen renderer and the window (internal to glrender): the
// programs, the buffers of each frame's uploads (made disks, or an unmade layer's points and
// sets) and the 4x multisampled framebuffers, in whatever OpenGL 4.5 core context is current
// when it is made, used and destroyed.

#include <epoxy/gl.h>

#include <functional>
#include <glm/mat4x4.hpp>
#include <string>
#include <vector>

#include "fabrica/glrender/offscreen.h"

namespace fabrica::gl {

inline constexpr int kAttachments = 4;  // colour, pass coverage, eye depth bits, object id

// The OpenGL renderer's name, of the current context.
std::string renderer_name();

// Draws one tile: `region` of the whole image (Region{} for all of it) into tile_w x tile_h.
using TileDrawer = std::function<Image(const Region& region, int tile_w, int tile_h)>;
// render_image()'s tiling and supersampling, for any way of drawing a tile: supersampled, the
// drawer gets regions of a k times larger image (with their pen_scale) and tiles k times larger.
Image render_tiled(const TileDrawer& draw, int width, int height,
                   const std::function<void(double)>& progress, int tile, bool layers = false,
                   int supersample = 1);

class Drawer {
 public:
  Drawer(int width, int height, bool layers);
  ~Drawer();
  Drawer(const Drawer&) = delete;
  Drawer& operator=(const Drawer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  void resize(int width, int height);
  // Draws the layers (see OffscreenRenderer::render) and resolves the samples into framebuffer().
  void draw(const std::vector<ViewDisks>& layers, const Camera& camera, const glm::vec4& background,
            const Region& region = {});
  // What draw() left, read back (top row first).
  Image read() const;
  // The resolved image: colour in attachment 0.
  GLuint framebuffer() const { return fbo; }

 private:
  void make_framebuffers();
  void free_framebuffers();
  int width_ = 0, height_ = 0;
  int attachments = 1;
  GLuint msaa_fbo = 0, msaa_depth = 0, fbo = 0;
  GLuint msaa_colour[kAttachments] = {}, colour[kAttachments] = {};
  // Draws a polygon layer's faces (colour and depth, or depth only) or its silhouette edges.
  void draw_faces(const Polygons& g, int object);
  void draw_edges(const Polygons& g, int object, float width);
  void upload(const Polygons& g);
  // draw()'s steps: the frame's matrices and viewport (the tile's part of the whole image),
  // clearing and the programs' view uniforms, one layer (polygon or point), one pass of a
  // layer's disks (or of `made`, a polygon layer's contour, in their place), and the samples
  // resolved into framebuffer().
  struct FrameView {
    glm::mat4 view_proj{1}, view{1}, projection{1};
    int vx = 0, vy = 0, vw = 0, vh = 0;
    float pen_scale = 1;
  };
  FrameView frame_view(const std::vector<ViewDisks>& layers, const Camera& camera,
                       const Region& region) const;
  void begin(const FrameView& v, const Camera& camera, const glm::vec4& background);
  void draw_polygon_layer(const ViewDisks& l, float pen_scale);
  // `clip_id`: the next opaque clip's stencil value, 0 where the stencil needs clearing.
  void draw_point_layer(const ViewDisks& l, const FrameView& v, const Camera& camera, int& clip_id);
  void draw_pass(const ViewDisks& l, Pass which, GLenum depth_func,
                 const std::vector<Disk>* made = nullptr);
  void resolve_samples();
  void colour_mask(GLboolean on);
  // Draws the triangles of `s` where they face the eye of `camera` by its normals
  // (ViewDisks::clip) into the stencil only, under the stencil state the caller set.
  void draw_mask(const SampledSurface& s, const glm::mat4& view_proj, const Camera& camera);
  GLuint mask = 0, mask_vao = 0;
  std::vector<GLint> mask_uniform;  // view_proj, eye, forward, perspective
  GLuint program = 0, silhouette = 0, vao = 0;
  struct DiskBuffer {
    GLuint name = 0;
    std::size_t capacity = 0;  // bytes
  };
  std::vector<DiskBuffer> disk_buffers;  // one per upload of a frame, in drawing order
  std::size_t uploads = 0;               // this frame's, so far
  // The next of this frame's buffers, holding `bytes` of `data`.
  GLuint pooled(const void* data, std::size_t bytes);
  // Unmade disks (ViewDisks::unmade): one instance a member of a draw's set, its index in the
  // point set from binding 1 (the members of each set in `members`, uploaded to
  // `member_buffers`); the points' positions, normals, halftone radii and tones in storage
  // buffers 0 to 3; the points' shading scale (PointDisks::scale) as a 1D texture on unit 1.
  GLuint point_vao = 0, point_scale_texture = 0, member_buffers[3] = {}, point_storage[4] = {};
  std::vector<std::uint32_t> members[3];
  std::vector<float> tones;
  std::size_t point_count = 0;   // of the layer uploaded
  std::size_t piece_points = 0;  // the most points a storage buffer's range holds
  void upload(const PointDisks& u);
  // Draws the members of set k (0 occluders, 1 silhouettes, 2 halftone) as instances of
  // `vertices` vertices, in pieces of piece_points points (`first_uniform`: first_point's).
  void draw_members(int set, GLenum mode, GLsizei vertices, GLint first_uniform);
  // Per disk program (plain, silhouette): unmade, shift, shade, toned, light, scale, diffuse,
  // ambient, alpha, first_point.
  GLint unmade_uniform[2][10] = {};
  // Polygon style: the programs, the mesh's buffers (position, diffuse, tone, triangles,
  // triangles with adjacency) and the shading scale as a 1D texture.
  GLuint faces = 0, edges = 0, mesh_vao = 0, mesh_buffers[5] = {}, scale_texture = 0;
  std::vector<GLint> face_uniform;  // view_proj, view, scale, object
  std::vector<GLint> edge_uniform;  // view_proj, view, viewport, half_width, colour, object
  const Polygons* uploaded = nullptr;
  GLint view_proj_loc = -1, view_loc = -1;
  GLint bias_loc = -1, eye_loc = -1, forward_loc = -1, perspective_loc = -1;  // halftone bias
  std::vector<GLint> silhouette_uniform;  // view, proj, viewport, width, perspective
  GLint max_viewport[2] = {0, 0};
};

}  // namespace fabrica::gl
