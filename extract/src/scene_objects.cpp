#include "fabrica/extract/scene_objects.h"

#include <cctype>

#include "fabrica/extract/mesh.h"
#include "fabrica/extract/point_cloud.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/smooth_surface.h"
#include "fabrica/extract/surface.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/ply.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica {
namespace fs = std::filesystem;
namespace {
// A PLY or OFF without faces or an XYZ file (is_mesh_file() is asked first).
bool point_set_file(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".ply" || ext == ".xyz" || ext == ".off";
}
// The object's `transform` (checked by the scene's reader).
ReadOptions read_options(const ObjectSpec& o) {
  ReadOptions r;
  r.transform = parse_nifti_transform(o.transform).value_or(NiftiTransform::automatic);
  return r;
}
}  // namespace

void resolve_style(ObjectSpec& o) {
  if (o.style_by_role && o.style == Style::polygons && !is_mesh_file(o.source) &&
      point_set_file(o.source))
    o.style = Style::points;
  o.style_by_role = false;
}

PointSet SceneVolumes::points(const ObjectSpec& o) {
  if (is_mesh_file(o.source)) {
    const Mesh mesh = read_mesh(o.source);
    try {
      return resample(mesh);
    } catch (const Error& e) {
      throw Error(FileLoc(o.source), e.reason());
    }
  }
  if (point_set_file(o.source)) return read_point_cloud(o.source);
  if (o.sampling == Sampling::voxels) {
    if (o.threshold) {
      IntensityVolume v = read_intensity_volume(o.source, read_options(o));
      return surface_points(threshold_mask(v, o.threshold->first, o.threshold->second), v.grid);
    }
    LabelVolume& v = volume(o);
    Selection sel;
    sel.labels = o.labels;
    sel.where = o.label_locations;
    LabelSets sets;
    const auto structures = resolve(sel, v, label_counts(v), sets);
    std::vector<std::int32_t> storage;
    return std::move(
        surface_points(labels_for(v, structures.at(0).labels, storage), v.grid, sets)[0]);
  }
  Grid grid;
  const Mesh mesh = surface(o, grid);
  try {
    return surface_samples(mesh, grid);
  } catch (const Error& e) {
    throw Error(FileLoc(o.source), "object \"" + o.name + "\": " + e.reason());
  }
}

Mesh SceneVolumes::surface(const ObjectSpec& o, Grid& grid) {
  auto named = [&](auto&& make) {
    try {
      return make();
    } catch (const Error& e) {
      throw Error(FileLoc(o.source), "object \"" + o.name + "\": " + e.reason());
    }
  };
  if (o.threshold) {
    IntensityVolume v = read_intensity_volume(o.source, read_options(o));
    grid = v.grid;
    const std::vector<std::uint8_t> mask =
        threshold_mask(v, o.threshold->first, o.threshold->second);
    return named([&] { return smooth_surface(mask, grid); });
  }
  LabelVolume& v = volume(o);
  Selection sel;
  sel.labels = o.labels;
  sel.where = o.label_locations;
  LabelSets sets;
  const auto structures = resolve(sel, v, label_counts(v), sets);
  grid = v.grid;
  std::vector<std::int32_t> storage;
  const auto& labels = labels_for(v, structures.at(0).labels, storage);
  return named([&] { return std::move(smooth_surfaces(labels, grid, sets)[0]); });
}

LabelVolume& SceneVolumes::volume(const ObjectSpec& o) {
  if (o.labels.empty())
    throw Error(FileLoc(o.source),
                "object \"" + o.name + "\" needs labels or a threshold to select a structure");
  // One read per volume however the scene spells its path ("masks/" and "masks", a link).
  std::error_code ec;
  fs::path key = fs::weakly_canonical(o.source, ec);
  if (ec) key = o.source.lexically_normal();
  if (!key.has_filename()) key = key.parent_path();
  auto& v = volumes_[{key, o.transform}];
  if (!v) v = std::make_shared<LabelVolume>(read_label_volume(o.source, read_options(o)));
  return *v;
}

SceneVolumes::Geometry SceneVolumes::geometry(const ObjectSpec& spec) {
  ObjectSpec o = spec;
  resolve_style(o);
  Geometry g;
  if (o.style == Style::polygons) {
    g.mesh = mesh(o);
    add_dot_sites(g.mesh);
    g.points = mesh_points(g.mesh);
  } else {
    g.points = points(o);
  }
  if (g.points.empty()) throw Error(FileLoc(o.source), "object \"" + o.name + "\" has no points");
  if (o.color_from_labels && !o.threshold && !o.labels.empty() && !is_mesh_file(o.source) &&
      !point_set_file(o.source)) {
    // The first label's colour in the volume's table, by number or by name as resolve() takes
    // them; none there, the object keeps its colour.
    const LabelVolume& v = volume(o);
    const std::string& first = o.labels.front();
    std::optional<std::int64_t> label;
    if (!first.empty() && first.find_first_not_of("-0123456789") == std::string::npos) {
      try {
        label = std::stoll(first);
      } catch (const std::exception&) {
      }
    } else if (v.table) {
      label = v.table->find(first);
    }
    if (label && v.table)
      if (const auto* rgb = v.table->colour_of(*label))
        g.label_colour = glm::vec3((*rgb)[0], (*rgb)[1], (*rgb)[2]) / 255.0f;
  }
  return g;
}

Mesh SceneVolumes::mesh(const ObjectSpec& o) {
  if (is_mesh_file(o.source)) return read_mesh(o.source);
  if (point_set_file(o.source))
    throw Error(FileLoc(o.source), "object \"" + o.name +
                                       "\" is a point set, which has no faces to draw as polygons "
                                       "(style = \"points\" draws it)");
  Grid grid;
  const Mesh m = surface(o, grid);
  return o.smooth > 0 ? smooth_mesh(m, o.smooth) : m;
}

SceneGeometry scene_geometry(const Scene& scene, const std::function<void(double)>& progress) {
  SceneVolumes volumes;
  SceneGeometry out;
  for (std::size_t n = 0; n < scene.objects.size(); ++n) {
    SceneVolumes::Geometry g = volumes.geometry(scene.objects[n]);
    out.meshes.push_back(std::move(g.mesh));
    out.points.push_back(std::move(g.points));
    out.label_colours.push_back(g.label_colour);
    if (progress) progress(double(n + 1) / scene.objects.size());
  }
  return out;
}

}  // namespace fabrica
