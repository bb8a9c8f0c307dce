#pragma once
// The points of a scene's objects (docs/scene-format.md): a PLY point set as it is, a mesh
// resampled (resample(), its defaults), or the surface points of a label selection or an
// intensity threshold on a volume.

#include <filesystem>
#include <map>
#include <memory>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/point_set.h"
#include "fabrica/illustrate/scene.h"

namespace fabrica {

// Reads each label volume once for all the objects that select from it.
class SceneVolumes {
 public:
  // The object's points. Throws Error naming the source for a point set without normals, an
  // object with neither labels nor a threshold, and every reading or selection error.
  PointSet points(const ObjectSpec& object);

 private:
  std::map<std::filesystem::path, std::shared_ptr<LabelVolume>> volumes_;
};

}  // namespace fabrica
