#pragma once
// Per-view disk sets: the 2005 paper's silhouette, occluder and halftone disks, as plain data
// that glrender and the exporters draw. No OpenGL here.

#include <array>
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <ostream>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/point_set.h"

namespace fabrica {

// The paper's drawing order: occluders first, then silhouettes (LEQUAL), then halftone.
enum class Pass : std::uint8_t { occluder, silhouette, halftone };

// An oriented disk in world millimetres; colour is RGBA in [0, 1], sRGB-encoded as the scene
// gives it.
struct Disk {
  glm::vec3 centre{0}, normal{0, 0, 1};
  float radius = 0;
  glm::vec4 colour{0, 0, 0, 1};
  Pass pass = Pass::occluder;
  int object = 0;
};
std::ostream& operator<<(std::ostream& os, const Disk& d);

// How occluder disks are coloured (the 2006 paper's styles; halftone is a separate pass).
enum class Shading {
  flat,       // the object colour
  standard,   // diffuse: colour x (ambient + (1 - ambient) max(0, L))
  cool_warm,  // Gooch's cool-to-warm scale blended with a toned object-colour scale
  discrete,   // k intensities (toon shading at k = 2) times the object colour
};

// The method's parameters (symbols are the papers'; shared/DESIGN.md defines them).
struct DiskParams {
  // False: no silhouettes at all. Points: every point an occluder (no silhouette set, as with
  // no point within T_sil); polygons: no silhouette edges, for glrender or the exporters.
  bool silhouettes = true;
  // Polygons: also find the visible parts of the object-space silhouette edges
  // (Polygons::visible_edges), which the exporters draw; glrender draws its own from the
  // adjacency, so the window, which redoes a view at every move, leaves them out.
  bool object_space_edges = true;
  // Points: also mark which silhouette disks are visible (ViewDisks::silhouette_visible), which
  // the exporters need for translucent objects; glrender's depth test does it per pixel.
  bool silhouette_visibility = true;
  // Points: make the disks (ViewDisks' vectors). False: leave them as the points' sets
  // (ViewDisks::unmade), which only glrender draws, for a tenth of the memory and time; the
  // exporters need the disks. No silhouette visibility then.
  bool make_disks = true;
  // Points of a closed set (PointSet::closed) that face away from the eye by more than
  // max(kHiddenFacing, T_sil) (n . v above it) lie behind the surface in front of them: with
  // this on, they are left out (no occluder or halftone disk), unless the rays start inside
  // the set's bounds (a perspective eye in them, an orthographic eye's plane through them). Not
  // the paper's method, whose occluders are all the other points: at the outline a tangent disk
  // behind the rim can reach in front of it, and culled it no longer covers what is there.
  bool cull_back_faces = false;
  // Points with a surface (PointSet::surface: a volume's smooth surface, a mesh): the
  // silhouette disks lie along that surface's contour (contour_disks()), one line of the pen's
  // width, and every point is an occluder. False, or points without one: the paper's
  // silhouette points, |n . v| <= T_sil. Polygons of a smooth surface (Mesh::smooth): the
  // silhouette is its contour (Polygons::contour) and its boundary edges, not the paper's
  // front/back edges, which zigzag along its crinkles; other meshes keep those.
  bool contours = true;
  double silhouette_threshold = 0.2;  // T_sil >= 0: silhouette where |n . v| <= T_sil
  double scale_all = 1.0;             // S_all > 0: occluder radius = S_all * spacing
  double scale_silhouette = 1.0;      // S_sil > 0: silhouette radius = S_sil * S_all * spacing
  double silhouette_shift = 0.1;      // silhouettes move this many spacings along their normals
  // Halftone disks, shifted as silhouettes, also move this many spacings toward the eye along
  // their rays (a depth bias that leaves them where they were on screen): a neighbour's
  // occluder, tilted with the surface's crinkles at grazing angles, does not cut them.
  double halftone_bias = 0.5;
  // Pixels > 0: the least width a silhouette disk covers on screen. A disk seen edge-on
  // projects to a segment of no width; renderers widen each disk's ellipse by this much so that
  // the line stays continuous at any zoom.
  double silhouette_width = 2.0;
  bool halftone = true;
  double halftone_intensity = 1.0;  // I_shd >= 0
  double halftone_area = 1.2;       // A_shd in [0, 2]
  double halftone_exponent = 1.0;   // n > 0
  Shading shading = Shading::flat;
  // Entries of the shading scale: the k intensities of discrete shading, the n colours of the
  // cool-to-warm scale (few entries give discrete cool-to-warm).
  int levels = 32;
  double ambient = 0.2;  // standard and discrete: the intensity where the light does not reach
  // Gooch's cool and warm colours (sRGB-encoded), to which alpha x and beta x the object colour
  // are added (Gooch et al. 1998: 0.2 and 0.6), and the weight of that cool-to-warm scale in
  // the blend with the toned scale, black to the object colour.
  glm::vec4 cool{0, 0, 170 / 255.0f, 1}, warm{170 / 255.0f, 170 / 255.0f, 0, 1};  // as the scene's
  double gooch_alpha = 0.2, gooch_beta = 0.6, blend = 0.5;
  // Perlin-noise modulation (2006 paper): turbulent 3D noise of features `noise_scale` mm across,
  // fixed to the model, scales each occluder's colour and each halftone disk's radius by
  // 1 + noise_amount (2 t - 1), t in [0, 1] the turbulence there. 0: none. `noise_seed` moves the
  // noise: the same seed gives the same picture.
  double noise_amount = 0, noise_scale = 8;
  std::uint32_t noise_seed = 0;
  glm::vec4 object_colour{1, 1, 1, 1};
  glm::vec4 silhouette_colour{0, 0, 0, 1};
  glm::vec4 halftone_colour{0, 0, 0, 1};
  // Unit vector toward the light; default_light(camera) when absent.
  std::optional<glm::dvec3> light;
};

// n . v beyond which a point of a closed set faces so far away that it is hidden (about 17
// degrees past edge-on): the margin keeps points whose estimated normal is off by less than
// that, near the outline.
inline constexpr double kHiddenFacing = 0.3;

// The image the view is drawn into, in pixels.
struct Viewport {
  int width = 800, height = 600;
  double aspect() const { return double(width) / double(height); }
};

// Polygon-style drawing (polygons.h), plain data as the disk sets are: glrender draws the faces
// and finds the silhouettes with the 2006 paper's two-pass z-buffer method; the exporters, which
// cannot, take the object-space silhouette edges.
// A straight piece of line in world millimetres.
struct Segment {
  glm::vec3 a{0}, b{0};
};

// The entries of a polygon object's shading scale.
inline constexpr int kScaleEntries = 1024;

struct Polygons {
  // Per vertex, in world millimetres: position, unit normal (the area-weighted mean of its
  // faces'), the diffuse term L = n . l in [-1, 1] there, and the factor Perlin noise puts on
  // the linear colour there (1 without noise).
  std::vector<glm::vec3> positions, normals;
  std::vector<float> diffuse, tone;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
  // The object's shading scale, sRGB with the object's alpha: entry i is shaded_colour() at
  // L = -1 + 2 i / (kScaleEntries - 1). A face's colour at a point is the entry nearest its L,
  // interpolated between the vertices (Gouraud shading of the intensity, then the scale), its
  // linear value times the interpolated tone.
  std::vector<glm::vec4> scale;
  glm::vec4 silhouette_colour{0, 0, 0, 1};
  int object = 0;  // as Disk::object
  // Per triangle, its vertices with the vertex across each edge, as OpenGL's triangles with
  // adjacency take them: v0, across v0-v1, v1, across v1-v2, v2, across v2-v0. Across a
  // boundary edge (an open mesh's rim, on one triangle only) stands the triangle's own third
  // vertex. glrender's silhouette pass draws a back face's edge where the face across it faces
  // the eye, and every boundary edge.
  // With Polygons::contour, an edge on two faces has its own first vertex across it, so it is
  // never drawn: the contour is the silhouette.
  std::vector<std::array<std::uint32_t, 6>> adjacency;
  // DiskParams::contours and a smooth surface (Mesh::smooth): its contour (mesh_contour(), from
  // the vertex normals) as silhouette disks, which glrender draws with the pen over the faces.
  std::vector<Disk> contour;
  // Object-space silhouettes for this view: the edges between a front- and a back-facing
  // triangle (with `contour`, its segments instead), and the boundary edges, cut to their
  // visible parts (visible_edges()).
  // `silhouette_edges` counts the edges before the cut.
  std::vector<Segment> visible_edges;
  std::size_t silhouette_edges = 0;
  bool empty() const { return triangles.empty(); }
  // The colour at vertex k, as glrender gives it there: the scale's entry nearest its L, the
  // linear value times its tone. For the exporters, whose faces blend vertex colours.
  glm::vec4 colour(std::size_t k) const;
  // Triangle t's one flat colour, for exporters that cannot blend across a face: the mean of
  // its vertices' colours.
  glm::vec4 face_colour(std::size_t t) const;
};

// One view's sets of one point object, per point, as classify_points() finds them: the sets
// without the disks, 5 bytes a point with halftone (13 with noise), where the disks take 52 bytes
// each. disks_of() makes the disks from them; classify() does both.
struct PointClasses {
  enum Set : std::uint8_t { silhouette, occluder, occluder_halftone, hidden };
  // Per point: the set it falls in (hidden: a culled back face, DiskParams::cull_back_faces).
  std::vector<std::uint8_t> set;
  // Per point, with DiskParams::halftone (else empty): the radius in mm of its halftone disk,
  // where `set` is occluder_halftone (elsewhere unspecified).
  std::vector<float> halftone;
  // Per point, with Perlin noise (DiskParams::noise_amount > 0; else empty): the factor
  // 1 + noise_amount (2 t - 1) on its occluder's colour, where `set` is occluder or
  // occluder_halftone (elsewhere unspecified).
  std::vector<double> tone;
  std::size_t silhouettes = 0, occluders = 0, halftones = 0, culled = 0;  // the sets' sizes
};

// The most entries of an unmade shading scale (PointDisks::scale): finer levels than these are
// picked among these.
inline constexpr int kUnmadeLevels = 4096;

// A point object's disks left unmade, as its points' sets (DiskParams::make_disks false): for
// glrender alone, which makes each disk in its vertex shader from its point, its set and these,
// as disks_of() does.
struct PointDisks {
  const PointSet* points = nullptr;  // not owned: the set classified, which must outlive this
  PointClasses classes;
  float occluder_radius = 0, silhouette_radius = 0;  // mm
  float shift = 0;  // mm along the normal: where the silhouette and halftone disks sit
  float bias = 0;   // mm toward the eye the halftone disks' corners then move (halftone_bias)
  glm::vec4 silhouette_colour{0, 0, 0, 1}, halftone_colour{0, 0, 0, 1};
  glm::vec3 light{0, 0, 1};  // unit, toward the light
  // An occluder's colour, as shaded_colour() gives it at L = n . l (in float): under `shading`;
  // standard: `diffuse` (the object's linear colour) x (ambient + (1 - ambient) max(0, L)),
  // sRGB-encoded; otherwise entry k of `scale`'s N (flat: the object colour alone), with
  // k = min(N - 1, floor(t N)), t = max(0, L) (discrete) or (1 + L) / 2 (cool-to-warm), as the
  // `levels` entries of the scale are picked (N = levels, at most kUnmadeLevels). Then its
  // linear value times the point's tone. Alpha is the object colour's.
  Shading shading = Shading::flat;
  glm::vec3 diffuse{1};
  float ambient = 0.2f, alpha = 1;
  std::vector<glm::vec4> scale;
  int object = 0;  // as Disk::object
  bool empty() const { return points == nullptr; }
};

struct ViewDisks {
  std::vector<Disk> occluders, silhouettes, halftone;
  // A polygon-style object's faces and silhouette edges (empty for a point-style one, whose
  // occluders and silhouettes are disks); its halftone disks are in `halftone`.
  Polygons polygons;
  // One flag per silhouette disk: its centre passes the depth of the occluder disks (within two
  // occluder radii: the disks of its own surface overlap it in depth near the rim).
  std::vector<std::uint8_t> silhouette_visible;
  // DiskParams::silhouette_width: the least on-screen width of a silhouette disk, in pixels.
  float silhouette_width = 2.0f;
  // Points left out as hidden back faces (DiskParams::cull_back_faces).
  std::size_t culled = 0;
  // With DiskParams::make_disks false, a point object's disks as its points' sets (the three
  // disk vectors are then empty).
  PointDisks unmade;
  // The surface a point object's points were sampled from, where its silhouettes are that
  // surface's contour (DiskParams::contours): glrender draws the occluder and halftone disks only
  // inside its projection, so that tangent disks at a sharp bend of the outline do not reach
  // past the contour's line. Null: not clipped (the exporters do not clip).
  std::shared_ptr<const SampledSurface> clip;
  // An opaque point object's surface under its disks (underlay_of(), polygons.h): where the
  // disks leave a gap (seen at a grazing angle, where the surface is crinkled within its cells),
  // the surface shows in the occluders' colours, not what lies behind it. glrender and the
  // exporters draw its faces behind the disks; it has no edges and no halftone. Empty with no
  // clip, and for a translucent object.
  Polygons underlay;
  std::size_t visible_silhouettes() const;
  // The disks of each set, made or not.
  std::size_t occluder_count() const;
  std::size_t silhouette_count() const;
  std::size_t halftone_count() const;
};

// Whether a layer is drawn blended: its object's opacity is below one, which its polygon faces'
// colours, its unmade points' alpha or its occluder disks' colours carry. glrender and every
// exporter decide by this one rule.
bool translucent(const ViewDisks& layer);

// The nearest disk at each pixel of a viewport: the depth along the view direction of the point
// where the ray through the pixel's centre meets it (infinity where none does), and its index in
// the disks rasterised (-1 where none). Rows top first.
struct DiskRaster {
  Viewport viewport;
  std::vector<float> depth;
  std::vector<std::int32_t> index;
};
DiskRaster rasterise(const std::vector<const Disk*>& disks, const Camera& camera,
                     const Viewport& viewport);

// The nearest depth at each pixel of `viewport` (DiskRaster's depth, without the index), on
// every core.
std::vector<float> nearest_depth(const std::vector<const Disk*>& disks, const Camera& camera,
                                 const Viewport& viewport);

// The pixels of `viewport` that `disks` cover (1), and of those the ones where they show in
// front of `front`, a nearest depth per pixel as nearest_depth() gives it (2); 0 elsewhere. This
// is glrender's LEQUAL depth test of its silhouette and halftone passes against the occluders'
// depth, at pixel centres. Each disk is grown by kShownGrowPx pixels (half a pixel: a pixel
// whose centre is that near is partly covered). With pen_px > 0 the disks are silhouette pens
// pen_px wide, each pixel taking the depth the silhouette shader gives it: the disk's plane
// inside the ellipse, the rim's in the pen's widening. For vector output, which draws whole
// disks: where a renderer with a depth buffer would hide them.
// With `shows`, also each disk's own: 2 where it shows at some pixel, 1 where it covers some
// and shows at none, 0 where it covers none.
inline constexpr double kShownGrowPx = 0.5;
std::vector<std::uint8_t> shown_pixels(const std::vector<const Disk*>& disks, const Camera& camera,
                                       const Viewport& viewport, const std::vector<float>& front,
                                       double pen_px = 0,
                                       std::vector<std::uint8_t>* shows = nullptr);

// The outlines of the pixels of `raster` where `mask` is `value`, in units of sx by sy a pixel
// (pixel (i, j) spans i sx .. (i + 1) sx): closed loops through the midpoints of the pixel edges
// between those pixels and the others, as marching squares between pixel centres finds them
// (straight along a row or column, cut at 45 degrees at a corner; pixels that meet only at a
// corner are apart), a point only where the way turns. Each loop has the pixels it bounds on
// its right (x right, y down), so outer outlines and holes run opposite ways: filled with the
// even-odd or the non-zero rule, the loops hold exactly the centres of those pixels.
std::vector<std::vector<glm::dvec2>> mask_outlines(const std::vector<std::uint8_t>& mask,
                                                   std::uint8_t value, const Viewport& raster,
                                                   double sx = 1, double sy = 1);

// A world point in pixels of `viewport` (x right, y down, pixel centres at .5) and its depth along
// the view direction, as glrender projects it; false behind a perspective eye.
bool project(const Camera& camera, const Viewport& viewport, const glm::dvec3& point, double& x,
             double& y, double& depth);
// The inverse: the world point at pixel position (x, y) of `viewport` and `depth` along the view
// direction.
glm::dvec3 unproject(const Camera& camera, const Viewport& viewport, double x, double y,
                     double depth);

// The largest side of the raster classify() tests silhouette visibility on.
inline constexpr int kVisibilityRaster = 2048;
// `viewport` scaled down to at most kVisibilityRaster a side (the same aspect).
Viewport visibility_viewport(const Viewport& viewport);

// The sets of `points` for one view (classify()'s first half): silhouette where |n . v| <= T_sil,
// v the unit vector from the eye (or the view direction); hidden where a closed set's back face
// is culled; otherwise occluder, with a halftone disk where its halftone scale is positive. On
// every core. `out`'s storage is reused: a caller classifying view after view into the same
// `out` allocates once.
void classify_points(const PointSet& points, const Camera& camera, const DiskParams& params,
                     PointClasses& out);

// A point's halftone dot: round on screen, facing the eye (a pen's stipple, not the paper's disk
// in the surface's plane, which seen obliquely drew slivers that merged into smears), of the
// oriented disk's projected area: `radius` (the halftone scale times the spacing) times
// sqrt(|n . v|), v the unit `ray` from the eye. So the tone holds where the points crowd on
// screen toward the contour. `lift` mm toward the eye keeps its rim in front of the surface's
// plane (at most three radii: it may not rise over a nearer surface's outline).
struct HalftoneDot {
  glm::vec3 normal;
  float radius = 0;
  double lift = 0;
};
HalftoneDot halftone_dot(const glm::dvec3& normal, const glm::dvec3& ray, float radius);

// The disks of `classes` (classify_points() of `points` under `params`), in the order of the
// points, on every core (classify() without the silhouette visibility).
ViewDisks disks_of(const PointClasses& classes, const PointSet& points, const Camera& camera,
                   const DiskParams& params, int object = 0);

// Splits `points` for one view: silhouette disks where |n . v| <= T_sil (v the unit vector from
// the eye, or the view direction), or along the contour of the points' surface where they have
// one (DiskParams::contours; made even when the other disks are not), occluder disks at the
// other points, halftone disks at the occluder points with a positive halftone scale; then,
// with `params.silhouette_visibility`,
// marks which silhouette disks are visible by rasterising the occluders' exact per-pixel depth
// over `viewport`. On every core; the disks come in the order of the points.
// With `params.make_disks` false, only the sets (classify_points()) and what glrender needs to
// make the disks are kept, in ViewDisks::unmade, which points at `points`: they must outlive
// the result. No visibility flags then; `viewport` sizes only the contour disks' pen.
ViewDisks classify(const PointSet& points, const Camera& camera, const Viewport& viewport,
                   const DiskParams& params = {}, int object = 0);

}  // namespace fabrica
