#pragma once
// Vector illustrations of the per-view disk sets (docs/export-vector.md): the visible disks as
// ellipses in painter's order, one group per object and pass, written as SVG or PDF through
// cairo, so that a print illustrator can edit, recolour and scale them without loss.

#include <cstddef>
#include <filesystem>
#include <glm/vec4.hpp>
#include <string>
#include <vector>

#include "fabrica/exporters/options.h"
#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/frame.h"

namespace fabrica::vector {

enum class Format { svg, pdf };

struct VectorSummary {
  std::size_t ellipses = 0;  // disks written
  std::size_t faces = 0;     // polygon objects' triangles written
  std::size_t segments = 0;  // polygon objects' silhouette pieces written
  std::size_t culled = 0;    // disks and triangles left out as hidden
  std::size_t groups = 0;    // one per object and non-empty pass
  std::size_t lines = 0;     // merged silhouette lines (merge_silhouettes)
  std::size_t bytes = 0;     // of the file written
  double width_pt = 0, height_pt = 0;
};

// Writes `path` (AtomicFile). Each disk becomes the ellipse it projects to (the affine image of
// its circle at its centre), filled with its colour; a silhouette disk is also stroked with the
// silhouette pen (ViewDisks::silhouette_width pixels), as glrender widens it. Hidden disks are
// left out: an occluder (and, with merge_silhouettes, a silhouette disk) when where it covers a
// pixel of the view no opaque occluder or halftone disk is nearer there, else its centre lies
// more than two radii behind the nearest one there; a silhouette or halftone disk when it is
// hidden at every pixel it covers on the clip's raster (shown_pixels()), or, covering none,
// when its centre is hidden so. The rest are drawn back to front within each group; the
// silhouette and halftone groups are clipped out of where glrender's depth test would hide them
// (not the merged lines). The groups are laid pass by pass, as glrender's one depth buffer
// orders them: the opaque objects' occluders (a polygon object's faces, silhouette and halftone
// with them), the farthest object first; then the point objects' halftone, then their
// silhouettes; the translucent objects last, each whole. A translucent object's occluders are
// drawn opaque in their group and the group laid over with the object's opacity, so it shows
// its nearest surface once, as glrender does. SVG groups carry the name "object / pass" as an
// Inkscape layer label and an id made from it; PDF groups are unnamed (cairo 1.16 writes no
// optional content). A polygon object's groups are its faces (the front faces not hidden, back
// to front, each filled with the mean of its vertices' colours), its silhouette (its visible
// silhouette pieces stroked silhouette_width pixels wide, round ends) and its halftone disks;
// its opaque faces hide the disks of other objects as occluders do. Throws Error.
VectorSummary write(const Frame& frame, const exporters::ExportOptions& options,
                    const std::filesystem::path& path, Format format);

}  // namespace fabrica::vector
