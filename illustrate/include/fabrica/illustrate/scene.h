#pragma once
// Scene files: one TOML file per illustration (docs/scene-format.md lists every key).
// Parsed in stages: TOML with every value's source location, then validated (unknown keys,
// types, ranges) and resolved (paths relative to the scene file), then built into a Scene.
// save_scene() writes a scene back, so load -> save -> load gives the same scene.

#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/composition.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {

struct OutputSpec {
  int width = 2400, height = 1800;   // pixels
  glm::vec4 background{1, 1, 1, 1};  // sRGB-encoded RGBA from "#rrggbb[aa]"
  double dpi = 300;                  // recorded in the image: the print size it is meant for
  // A paper size ("A4", "A3-landscape", "letter"; see paper_size_mm) that set width and height
  // from dpi; empty when the scene gave width and height.
  std::string paper;
  bool operator==(const OutputSpec&) const = default;
};

struct CameraSpec {
  // A named view, or an explicit eye (with target and up); neither means "left".
  std::optional<AnatomicalView> view;
  std::optional<glm::dvec3> eye;
  glm::dvec3 target{0}, up{0, 0, 1};
  Projection projection = Projection::perspective;
  double fov_deg = 30.0;            // (0, 180)
  std::optional<double> height_mm;  // orthographic; framed to fit when absent
  bool operator==(const CameraSpec&) const = default;
};

struct LightSpec {
  // Unit vector toward the light in camera space (x right, y up, z toward the viewer);
  // absent: the default upper left, behind the viewer.
  std::optional<glm::dvec3> direction;
  bool operator==(const LightSpec&) const = default;
};

// The method's parameters as DiskParams starts them (disks.h): every default of the specs below
// that is one of them is taken from here, so the scene and the method cannot disagree.
inline constexpr DiskParams kMethodDefaults{};

struct SilhouetteSpec {
  bool draw = true;  // false: no silhouette (the 2006 paper's container may go without)
  double threshold = kMethodDefaults.silhouette_threshold;  // T_sil in [0, 1]
  double scale = kMethodDefaults.scale_silhouette;          // S_sil > 0
  // Pixels > 0: the least width of the line on screen.
  double width = kMethodDefaults.silhouette_width;
  glm::vec4 color = kMethodDefaults.silhouette_colour;
  bool operator==(const SilhouetteSpec&) const = default;
};

struct HalftoneSpec {
  double intensity = kMethodDefaults.halftone_intensity;  // I_shd >= 0
  double area = kMethodDefaults.halftone_area;            // A_shd in [0, 2]
  double exponent = kMethodDefaults.halftone_exponent;    // n > 0
  bool operator==(const HalftoneSpec&) const = default;
};

struct ShadeSpec {
  // The scale's entries: k for discrete (default 3), n for cool-warm (default 32; a few give
  // discrete cool-to-warm). Absent: the default of the object's shading.
  std::optional<int> levels;
  double ambient = kMethodDefaults.ambient;  // [0, 1], standard and discrete
  // Gooch's cool and warm colours, "#0000aa", "#aaaa00".
  glm::vec4 cool = kMethodDefaults.cool, warm = kMethodDefaults.warm;
  // [0, 1]: the cool-to-warm scale's weight against the toned scale.
  double blend = kMethodDefaults.blend;
  bool operator==(const ShadeSpec&) const = default;
};

struct NoiseSpec {
  double amount = kMethodDefaults.noise_amount;  // [0, 1]: 0 is no noise
  double scale = kMethodDefaults.noise_scale;    // mm > 0: the size of the noise's features
  int seed = static_cast<int>(kMethodDefaults.noise_seed);  // >= 0
  bool operator==(const NoiseSpec&) const = default;
};

// An object's role (the 2006 paper's, Sec. 2.3), drawing style, shading and, for a volume's
// selection, how it becomes points. A scene file writes each as to_string() gives it, and the
// scene's reader takes only those words. Role::none is the empty word: no role.
enum class Role { none, focus, context, container };
enum class Style { points, polygons };
enum class SceneShading { standard, halftone, cool_warm, discrete, none };
enum class Sampling { surface, voxels };
std::string to_string(Role role);
std::string to_string(Style style);
std::string to_string(SceneShading shading);
std::string to_string(Sampling sampling);

struct ObjectSpec {
  std::string name;
  std::filesystem::path source;     // absolute, resolved against the scene's folder
  std::vector<std::string> labels;  // numbers or names from the volume's label table
  std::optional<std::pair<double, double>> threshold;  // intensity [lo, hi]
  Role role = Role::none;
  Style style = Style::points;
  // The style is the container role's polygons, not the scene's word: a point-set source, which
  // has no faces, is then drawn as points (resolve_style() in extract/), where a `style =
  // "polygons"` the scene gives is an error. save_scene() leaves such a style to the role.
  bool style_by_role = false;
  SceneShading shading = SceneShading::halftone;
  glm::vec4 color{0.8f, 0.8f, 0.8f, 1};
  // The colour is the label table's for the object's first label, where the table has one
  // (`color = "labels"`, and the default for an object with no role and no colour): `color`
  // above stays the scene's; drawn_object() (frame.h) takes the colour SceneVolumes::geometry()
  // in extract/ found.
  bool color_from_labels = false;
  double opacity = 1.0;  // [0, 1]
  // Degree of interest (doi) in (0, 1], or none: scales the opacity by the interest relative to
  // the most interesting object at the same nesting level when the scene is drawn
  // (interest_opacities()); the scene keeps the opacity it was given.
  std::optional<double> interest;
  double scale = kMethodDefaults.scale_all;  // S_all > 0
  // Further steps of Laplace smoothing (smooth_mesh()) on a volume's smooth surface drawn as
  // polygons; 0 .. 1000.
  int smooth = 0;
  // How a volume's selection becomes points: surface, blue noise on its smooth surface
  // (smooth_surface() in extract/), or voxels, the 2005 paper's one-voxel shell with normals
  // from the smoothed mask gradient (surface_points()).
  Sampling sampling = Sampling::surface;
  // Which of a NIfTI volume's transforms places its voxels: "auto" (the sform where sform_code
  // > 0, else the qform), "qform" or "sform" (extract/'s NiftiTransform).
  std::string transform = "auto";
  // Points: leave out those facing away from the eye on a closed surface (DiskParams::
  // cull_back_faces).
  bool cull = kMethodDefaults.cull_back_faces;
  SilhouetteSpec silhouette;
  HalftoneSpec halftone;
  ShadeSpec shade;
  NoiseSpec noise;
  int line = 0;  // where the object's table starts in the file
  // Where each of `labels` is written in the scene file, for messages (a misspelt label is the
  // scene's line and column, not the volume's); not compared.
  std::vector<FileLoc> label_locations;
  bool operator==(const ObjectSpec& o) const;
};

struct Scene {
  std::filesystem::path file;
  OutputSpec output;
  CameraSpec camera;
  LightSpec light;
  std::vector<ObjectSpec> objects;
  // The objects' names in the order to draw them, overriding the computed one (every object
  // once; empty: computed).
  std::vector<std::string> order;
  bool operator==(const Scene& o) const;
};
std::ostream& operator<<(std::ostream& os, const Scene& s);

// Throws Error "scene.toml:12:7: \"threshold\": must be in [0, 1], got 1.5" for a TOML syntax
// error, an unknown or misspelled key, a wrong type, a value out of range, a missing source.
Scene load_scene(const std::filesystem::path& path);

// The order to draw the scene's objects in: the scene's `order` when it gives one, else
// composition_order() of the objects' opacities as drawn (interest_opacities() times colour
// alpha) and `nested`.
std::vector<std::size_t> drawing_order(const Scene& scene, const Nesting& nested);

// The 2006 paper's degree of interest (Section 2.3: "objects that lie within the same nesting
// level from the viewer are given transparencies inversely proportional to their degree of
// interest"): each object's opacity as drawn. Objects at the same nesting level are those
// enclosed by as many objects (`nested` as nesting() gives it, in scene order). An object with
// an `interest` has its opacity times its interest over the highest interest among the objects
// of its level that have one: the most interesting keeps its opacity, the others grow more
// transparent as their interest falls. Objects without an interest keep theirs. The scene is
// not changed, so a scene saved after drawing keeps the opacities it was given.
std::vector<double> interest_opacities(const Scene& scene, const Nesting& nested);

// Width and height in mm of A5, A4, A3, A2, letter or legal, portrait, or with "-landscape"
// appended; nullopt for another name.
std::optional<glm::dvec2> paper_size_mm(const std::string& name);
// The same from text; `path` names the file in messages and anchors relative paths.
Scene parse_scene(const std::string& text, const std::filesystem::path& path);
// TOML text that parse_scene reads back to an equal scene.
std::string save_scene(const Scene& scene);

// The 2006 paper's defaults for the object's role (Sec. 2.3): focus a saturated warm colour,
// halftone, opaque, the thickest silhouette (scale 1.5, 3 px); context a cooler colour,
// cool-to-warm, outlined; container very translucent (0.25), a light skin-like colour, standard
// shading, polygons (the isosurface of a volume's selection, a mesh as it is), a thin line. No
// role: nothing changes. load_scene() applies them before the object's own keys, so every default
// can be overridden.
void apply_role(ObjectSpec& object);

// The method's parameters for one scene object (its colours, T_sil, S_all, S_sil, pen width,
// halftone and opacity), with `light` (world, toward the light; absent: the default light).
// `opacity`, where given, is the one drawn (interest_opacities()) in place of the object's own.
DiskParams disk_params(const ObjectSpec& object, const std::optional<glm::dvec3>& light = {},
                       std::optional<double> opacity = {});
// The entries of the object's shading scale: its own `levels`, else 3 for discrete shading and
// the method's 32 (DiskParams::levels) for cool-to-warm.
int shade_levels(const ObjectSpec& object);
// The scene's light as a world direction for this camera (LightSpec is in camera space);
// nullopt for the default light.
std::optional<glm::dvec3> world_light(const LightSpec& light, const Camera& camera);

// The camera as an explicit eye, target and up (replacing a named view), so a saved scene
// reopens where it was left.
void store_camera(Scene& scene, const Camera& camera);
// save_scene() into scene.file, atomically. Throws Error.
void write_scene_file(const Scene& scene);

// "#rrggbb" or "#rrggbbaa" to RGBA in [0, 1]; nullopt if malformed.
std::optional<glm::vec4> parse_color(const std::string& text);
std::string format_color(const glm::vec4& color);

}  // namespace fabrica
