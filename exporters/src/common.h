#pragma once
// What the exporters share (internal to exporters/): how a layer's disks are chosen for a
// renderer that hides by depth, the silhouette pen in millimetres, and safe file names.

#include <cmath>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica::exporters {

inline constexpr const char* kPassName[] = {"occluder", "silhouette", "halftone"};

// Refuses layers whose disks were left unmade (DiskParams::make_disks false), which only
// glrender draws: an exporter given one would write nothing of it.
inline void require_made_disks(const std::vector<ViewDisks>& layers, const FileLoc& where) {
  for (const ViewDisks& l : layers)
    if (!l.unmade.empty())
      throw Error(where,
                  "a layer's disks were left unmade (DiskParams::make_disks false), which only "
                  "glrender draws; classify it with make_disks to export it");
}

// Whether silhouette disk `n` of `l` is exported. Behind an opaque surface a renderer that hides
// by depth (POV-Ray, Cycles) hides a silhouette disk exactly as glrender's depth test does,
// partly hidden disks included; through a translucent one it would show, so only the disks
// classify() found visible go in.
inline bool exported_silhouette(const ViewDisks& l, std::size_t n, bool translucent) {
  return !translucent || (n < l.silhouette_visible.size() && l.silhouette_visible[n]);
}

// The size of one pixel in millimetres at a world point, for an image `height` pixels high:
// what the silhouette pen (ViewDisks::silhouette_width pixels) is at that depth. Zero or less
// behind a perspective eye.
class PixelSize {
 public:
  PixelSize(const Camera& camera, int height)
      : perspective_(camera.projection == Projection::perspective),
        eye_(camera.eye),
        forward_(camera.forward()),
        per_depth_(2.0 * std::tan(camera.fov_deg * M_PI / 360.0) / height),
        ortho_(camera.height_mm / height) {}
  double at(const glm::dvec3& p) const {
    return perspective_ ? glm::dot(p - eye_, forward_) * per_depth_ : ortho_;
  }

 private:
  bool perspective_;
  glm::dvec3 eye_, forward_;
  double per_depth_, ortho_;
};

// A polygon layer's mesh (its triangles over its vertices).
inline Mesh mesh_of(const Polygons& g) {
  Mesh m;
  m.vertices = g.positions;
  m.triangles = g.triangles;
  return m;
}

// The faces of a polygon layer a view shows: front-facing, and the nearest at some pixel of
// `raster` (the layer's own triangle raster), or with the midpoint no more than two pixels'
// width behind the nearest surface there (or off the raster). What glrender blends of a
// translucent object, its nearest surface: the vector exporter draws these faces, POV-Ray gets
// only these of a translucent mesh, so that no ray meets a second layer of it.
inline std::vector<std::uint8_t> shown_faces(const Mesh& mesh, const Camera& camera,
                                             const DiskRaster& raster) {
  std::vector<std::uint8_t> shown = front_facing(mesh, camera);
  std::vector<std::uint8_t> owns(mesh.triangles.size(), 0);
  for (const std::int32_t i : raster.index)
    if (i >= 0) owns[static_cast<std::size_t>(i)] = 1;
  const PixelSize pixel(camera, raster.viewport.height);
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    if (!shown[k] || owns[k]) continue;
    const auto& t = mesh.triangles[k];
    const glm::dvec3 mid = (glm::dvec3(mesh.vertices[t[0]]) + glm::dvec3(mesh.vertices[t[1]]) +
                            glm::dvec3(mesh.vertices[t[2]])) /
                           3.0;
    double x = 0, y = 0, z = 0;
    if (!project(camera, raster.viewport, mid, x, y, z)) {
      shown[k] = 0;
      continue;
    }
    const int i = int(std::floor(x)), j = int(std::floor(y));
    shown[k] = i < 0 || j < 0 || i >= raster.viewport.width || j >= raster.viewport.height ||
               z <= raster.depth[std::size_t(j) * raster.viewport.width + i] + 2 * pixel.at(mid);
  }
  return shown;
}

// The disks of a translucent point layer a view shows, its nearest surface (what glrender blends
// once a sample, its occluders' depth drawn first): each disk nearest at some pixel of `raster`
// (the layer's own occluders rasterised), or with the centre no more than two occluder radii
// behind the nearest there (a surface that close behind is the same surface, as classify()
// takes it), or off the raster. POV-Ray gets only these, so that no ray meets a second layer of
// the object, nor the halftone dots of its far side through its near one.
inline std::vector<std::uint8_t> shown_disks(const std::vector<Disk>& disks,
                                             const std::vector<Disk>& occluders,
                                             const Camera& camera, const DiskRaster& raster) {
  std::vector<std::uint8_t> shown(disks.size(), 0);
  const bool own = &disks == &occluders;  // the raster's own disks: an owner is shown
  if (own)
    for (const std::int32_t i : raster.index)
      if (i >= 0) shown[static_cast<std::size_t>(i)] = 1;
  const double tolerance = 2.0 * (occluders.empty() ? 0.0 : double(occluders.front().radius));
  for (std::size_t k = 0; k < disks.size(); ++k) {
    if (shown[k]) continue;
    double x = 0, y = 0, z = 0;
    if (!project(camera, raster.viewport, glm::dvec3(disks[k].centre), x, y, z)) continue;
    const int i = int(std::floor(x)), j = int(std::floor(y));
    shown[k] = i < 0 || j < 0 || i >= raster.viewport.width || j >= raster.viewport.height ||
               z <= raster.depth[std::size_t(j) * raster.viewport.width + i] + tolerance;
  }
  return shown;
}

// The stem the exporters name a layer's files and groups with: its number in drawing order, two
// digits at least, and its name made safe (safe_file_name(): no dots, at most 40 characters;
// "03-hippocampus").
inline std::string layer_stem(std::size_t layer, const std::string& name) {
  std::string n = std::to_string(layer);
  if (n.size() < 2) n.insert(0, 2 - n.size(), '0');
  return n + "-" + safe_file_name(name, /*dots=*/false, 40, "object");
}

}  // namespace fabrica::exporters
