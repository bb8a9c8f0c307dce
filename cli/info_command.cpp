#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <set>
#include <string>

#include "args.h"
#include "commands.h"
#include "fabrica/extract/label_table.h"
#include "fabrica/extract/mesh.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/ply.h"

namespace fabrica::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHelp =
    R"(usage: fabrica info FILE [--labels-file TABLE] [--transform auto|qform|sform]

Prints what FILE holds. Volumes (NIfTI, NRRD, MetaImage, INRIMAGE, FreeSurfer MGH/MGZ, a DICOM
folder): size, spacing, origin, orientation, value range, and for label images every label
present with its voxel count and name. Point sets (PLY): point count, bounds, spacing and
provenance. Meshes (OBJ, OFF, STL, PLY with faces): vertex, face and edge counts and bounds.

NIfTI: both transforms (qform, sform) and which one places the voxels: the sform where
sform_code > 0, else the qform, else pixdim alone (nibabel's rule), or the one --transform
names; a warning where the two disagree by more than 0.1 mm or 0.1 degree.
)";

bool is_ply(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".ply";
}

// Prints -0 as 0.
double z(double v) { return v == 0 ? 0.0 : v; }

void print_grid(const Grid& g) {
  std::printf("size         %lld x %lld x %lld voxels (%lld)\n", (long long)g.size[0],
              (long long)g.size[1], (long long)g.size[2], (long long)g.voxels());
  std::printf("spacing      %g x %g x %g mm\n", g.spacing.x, g.spacing.y, g.spacing.z);
  std::printf("origin       %g %g %g mm (RAS, centre of voxel 0,0,0)\n", z(g.origin.x),
              z(g.origin.y), z(g.origin.z));
  std::printf("orientation  %s (i, j, k toward)\n", g.orientation().c_str());
  for (int a = 0; a < 3; ++a)
    std::printf("  axis %c     %+.6f %+.6f %+.6f\n", "ijk"[a], z(g.direction[a].x),
                z(g.direction[a].y), z(g.direction[a].z));
  const glm::dvec3 lo = g.world(glm::dvec3(0)),
                   hi = g.world(glm::dvec3(g.size[0] - 1, g.size[1] - 1, g.size[2] - 1));
  std::printf("extent       %g x %g x %g mm\n", g.size[0] * g.spacing.x, g.size[1] * g.spacing.y,
              g.size[2] * g.spacing.z);
  std::printf("corners      (%g, %g, %g) .. (%g, %g, %g) mm\n", z(lo.x), z(lo.y), z(lo.z), z(hi.x),
              z(hi.y), z(hi.z));
}

void print_transform(const char* name, int code, const glm::dmat4& m) {
  std::printf("  %s      code %d: ", name, code);
  for (int r = 0; r < 3; ++r)
    std::printf("%s[%g %g %g %g]", r ? " " : "", z(m[0][r]), z(m[1][r]), z(m[2][r]), z(m[3][r]));
  std::printf("\n");
}

void print_nifti(const NiftiGeometry& n) {
  std::printf("transform    %s%s\n", n.used.c_str(),
              n.used == "pixdim" ? " (qform_code and sform_code 0: spacing alone)" : "");
  print_transform("qform", n.qform_code, n.qform);
  print_transform("sform", n.sform_code, n.sform);
  if (n.qform_code > 0 && n.sform_code > 0)
    std::printf("  apart      %.3g mm at the corners, %.3g degrees between axes%s\n", n.offset_mm,
                n.angle_deg, n.disagree() ? " (they disagree)" : "");
}

}  // namespace

int info_command(int argc, char** argv) {
  Args args;
  args.flag("--help", "-h");
  args.value("--labels-file");
  args.value("--transform");
  args.parse(argc, argv, 2);
  if (args.has("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().size() != 1)
    throw Error(FileLoc("command line"), "fabrica info takes one FILE");
  const fs::path path = args.positional()[0];

  if (is_mesh_file(path)) {
    MeshInfo m = read_mesh_info(path);
    std::printf(
        "file         %s\nkind         mesh\nvertices     %zu\nfaces        %zu (%zu "
        "triangles)\nedges        %zu\n",
        path.c_str(), m.vertices, m.faces, m.triangles, m.edges);
    std::cout << "bounds       " << m.bounds << "\n";
    return 0;
  }
  if (is_ply(path)) {
    PointSet p = read_ply(path);
    Bounds b = p.bounds();
    std::printf(
        "file         %s\nkind         point set (PLY)\npoints       %zu\nnormals      %s\n",
        path.c_str(), p.size(), p.normals.empty() ? "no" : "yes");
    if (p.spacing > 0)
      std::printf("spacing      %g mm\n", p.spacing);
    else
      std::printf("spacing      not stored (estimated when it is read)\n");
    std::cout << "bounds       " << b << " mm\n";
    for (const auto& line : p.provenance) std::printf("provenance   %s\n", line.c_str());
    return 0;
  }

  if (std::string e = path.extension().string(); e == ".off" || e == ".OFF") {
    const std::vector<glm::dvec3> v = read_off_vertices(path);  // no faces: a point set
    Bounds b;
    for (const auto& x : v) b.add(glm::vec3(x));
    std::printf("file         %s\nkind         point set (OFF, no faces)\npoints       %zu\n",
                path.c_str(), v.size());
    std::printf("normals      no (estimated when it is read)\n");
    if (!v.empty()) std::cout << "bounds       " << b << " mm\n";
    return 0;
  }

  ReadOptions options = volume_read_options(args);
  // The header and the voxels are read apart: each warning is printed once.
  std::set<std::string> said;
  options.warning = [&said](const std::string& line) {
    if (said.insert(line).second) std::fprintf(stderr, "%s\n", line.c_str());
  };
  ImageInfo info = read_image_info(path, options);
  std::printf("file         %s\nkind         volume, %s voxels\n", path.c_str(),
              info.component.c_str());
  print_grid(info.grid);
  if (info.nifti) print_nifti(*info.nifti);
  if (info.integral) {
    LabelVolume v = read_label_volume(path, options);
    if (auto t = args.get("--labels-file")) v.table = read_label_table(*t);
    auto counts = label_counts(v);
    if (!v.layers.empty())
      std::printf(
          "layers       %zu (overlapping segments; layer k's value v is label k * %d + v)\n",
          v.layers.size(), kLayerStride);
    std::printf("value range  %d .. %d\n", counts.begin()->first, counts.rbegin()->first);
    std::printf("label table  %s\n",
                v.table ? v.table->source.c_str() : "(none found beside the volume)");
    std::printf("labels       %zu non-zero labels present\n", counts.size() - counts.count(0));
    const double voxel_mm3 = info.grid.spacing.x * info.grid.spacing.y * info.grid.spacing.z;
    const bool colours = v.table && !v.table->colours.empty();
    for (const auto& [label, count] : counts) {
      std::string name = v.table ? v.table->name_of(label) : "";
      char colour[16] = "";
      if (const auto* rgb = colours ? v.table->colour_of(label) : nullptr)
        std::snprintf(colour, sizeof colour, "  #%02x%02x%02x", (*rgb)[0], (*rgb)[1], (*rgb)[2]);
      else if (colours)
        std::snprintf(colour, sizeof colour, "  %7s", "");
      std::printf("  %8d  %12lld voxels  %12.1f mm3%s  %s\n", label, (long long)count,
                  count * voxel_mm3, colour, name.c_str());
    }
  } else {
    ReadOptions lenient = options;
    lenient.allow_nonfinite = true;
    IntensityVolume v = read_intensity_volume(path, lenient);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
    std::size_t nan = 0;
    for (float x : v.values) {
      if (std::isnan(x)) {
        ++nan;
        continue;
      }
      lo = std::min<double>(lo, x);
      hi = std::max<double>(hi, x);
      sum += x;
    }
    std::printf("value range  %g .. %g (mean %g)\n", lo, hi,
                sum / std::max<double>(1, v.values.size() - nan));
    if (nan || v.nonfinite)
      std::printf(
          "non-finite   %lld voxels are NaN or infinite in the file (ITK 5.2 reads them as 0)\n",
          static_cast<long long>(std::max<std::int64_t>(nan, v.nonfinite)));
  }
  return 0;
}

}  // namespace fabrica::cli
