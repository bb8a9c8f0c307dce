#include "fabrica/extract/scene_objects.h"

#include <cctype>

#include "fabrica/extract/mesh.h"
#include "fabrica/extract/point_cloud.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/surface.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/ply.h"

namespace fabrica {

PointSet SceneVolumes::points(const ObjectSpec& o) {
  if (is_mesh_file(o.source)) {
    const Mesh mesh = read_mesh(o.source);
    try {
      return resample(mesh);
    } catch (const Error& e) {
      throw Error(FileLoc(o.source), e.reason());
    }
  }
  std::string ext = o.source.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply" || ext == ".xyz") return read_point_cloud(o.source);
  if (o.threshold) {
    IntensityVolume v = read_intensity_volume(o.source);
    return surface_points(threshold_mask(v, o.threshold->first, o.threshold->second), v.grid);
  }
  if (o.labels.empty())
    throw Error(FileLoc(o.source),
                "object \"" + o.name + "\" needs labels or a threshold to select a structure");
  auto& v = volumes_[o.source];
  if (!v) v = std::make_shared<LabelVolume>(read_label_volume(o.source));
  Selection sel;
  sel.labels = o.labels;
  LabelSets sets;
  resolve(sel, *v, label_counts(v->labels), sets);
  return std::move(surface_points(v->labels, v->grid, sets)[0]);
}

}  // namespace fabrica
