#pragma once
// The geometry of a scene's objects (docs/scene-format.md). Points: a PLY point set as it is, a
// mesh resampled (resample(), its defaults), or a volume's selection (labels or an intensity
// threshold) as blue noise on its smooth surface (surface_samples()), or, with `sampling =
// "voxels"`, the 2005 paper's shell points. Polygons: a mesh as it is, or the selection's smooth
// surface.

#include <filesystem>
#include <functional>
#include <glm/vec3.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/frame.h"
#include "fabrica/illustrate/mesh.h"
#include "fabrica/illustrate/point_set.h"
#include "fabrica/illustrate/scene.h"

namespace fabrica {

// The style the object is drawn in: a style the container role gave (ObjectSpec::style_by_role)
// falls back to points for a point-set source (a PLY without faces, XYZ), which has no faces to
// draw; then the style is the object's own. Reads no more than a PLY's header.
void resolve_style(ObjectSpec& object);

// Reads each label volume once for all the objects that select from it.
class SceneVolumes {
 public:
  // The object's points. Throws Error naming the source for a point set without normals, an
  // object with neither labels nor a threshold, and every reading or selection error.
  PointSet points(const ObjectSpec& object);
  // The object's mesh, for polygon style: a mesh file as it is read (read_mesh(), repaired), or
  // the smooth surface of the volume's selection (smooth_surface()), smoothed by
  // `object.smooth` further steps of smooth_mesh() where it asks for them.
  // Throws Error naming the source for a point set, which has no faces, and as points() does.
  Mesh mesh(const ObjectSpec& object);
  // The object as it is drawn, in the style resolve_style() gives it (the spec is not changed):
  // polygons, the mesh and its vertices as points (mesh_points(), for framing and nesting);
  // points, no mesh and the points. An object that takes its colour from the labels
  // (ObjectSpec::color_from_labels) has its first label's colour in the volume's table as
  // `label_colour`, where the table has one (drawn_object() applies it). Throws as points() and
  // mesh() do, and for an object with no points.
  struct Geometry {
    Mesh mesh;
    PointSet points;
    std::optional<glm::vec3> label_colour;  // in [0, 1]
  };
  Geometry geometry(const ObjectSpec& object);
  // How many label volumes have been read (each once, by its canonical path).
  std::size_t volumes_read() const { return volumes_.size(); }

 private:
  LabelVolume& volume(const ObjectSpec& object);
  // The smooth surface of the object's selection in its volume, and the volume's grid.
  Mesh surface(const ObjectSpec& object, Grid& grid);
  // By source and NIfTI transform.
  std::map<std::pair<std::filesystem::path, std::string>, std::shared_ptr<LabelVolume>> volumes_;
};

// Every object's geometry (SceneVolumes::geometry()), in the scene's order, each volume read
// once; `progress`, where given, is told the share done after each object. What resolve() and
// classify_scene() (frame.h) take. Throws as geometry() does.
struct SceneGeometry {
  std::vector<PointSet> points;
  std::vector<Mesh> meshes;
  LabelColours label_colours;
};
SceneGeometry scene_geometry(const Scene& scene, const std::function<void(double)>& progress = {});

}  // namespace fabrica
