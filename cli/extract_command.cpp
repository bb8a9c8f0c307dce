#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "args.h"
#include "commands.h"
#include "fabrica/extract/label_table.h"
#include "fabrica/extract/mesh.h"
#include "fabrica/extract/point_cloud.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/smooth_surface.h"
#include "fabrica/extract/subsample.h"
#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/parallel.h"
#include "fabrica/illustrate/ply.h"
#include "progress.h"

namespace fabrica::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHelp = R"(usage: fabrica extract VOLUME -o OUT.ply [selection] [options]
       fabrica extract MESH -o OUT.ply [--spacing MM | --points N] [--seed S]

Surface points and outward normals of segmented structures, in RAS millimetres, written
as binary PLY (float x y z nx ny nz; spacing and provenance in the header). By default the
points are blue noise on the structure's smooth surface (surface nets smoothed with every
voxel centre kept on its side, thick slices interpolated), half a smallest voxel spacing
apart.

selection (one of):
  --label N|NAME       a label number, or a name from the label table beside the volume;
                       repeat for the union of several labels
  --all-labels         one point set per non-zero label: -o names a folder, files are
                       named after the labels
  --threshold LO[:HI]  voxels with LO <= value <= HI (e.g. bone in CT: --threshold 300)

options:
  --labels-file FILE   label table to use instead of the one found beside the volume
  --transform WHICH    NIfTI: auto (default: the sform where sform_code > 0, else the
                       qform, as nibabel, FSL and ANTs), qform or sform
  --sampling METHOD    surface (default) or voxels: the 2005 paper's one-voxel shell, a
                       point a surface voxel, for comparison
  --spacing MM         surface: MM between points; voxels: at most one point per MM cube
  --seed S             surface: picks the sample (default 0)
voxels sampling only:
  --smooth MM          Gaussian sigma for normals (default: the largest voxel
                       spacing, at most twice the smallest)
  --normals METHOD     smoothed (default) or binary (the raw mask gradient, for comparison)
  --no-subvoxel        keep points at voxel centres (default: on the smoothed surface)
  --subsample K        subsample to at most one point per K voxels
both:
  --threads N          worker threads (default: one per core)
  --quiet, -q          print nothing but errors
  --verbose, -v        print timings

--mesh writes the selection's smooth surface instead (the same one the points lie on and
the polygon style draws: closed, wound outward) as OUT.ply or OUT.obj; --smooth-mesh N
smooths it further (N steps of OpenMesh's Laplace smoother).
A point CLOUD (PLY without faces, or XYZ) without normals gets them estimated (CGAL's jet
fitting and minimum-spanning-tree orientation, outward).
A MESH (OBJ, OFF, PLY with faces, STL, read through OpenMesh; coordinates taken as mm) is
resampled into a uniform blue-noise point set with normals interpolated from the surface
(sharp edges keep their sides' normals): --spacing MM between points, or --points N
(default: one per mm^2 of surface, at least 20000); --seed S picks the sample.
)";

}  // namespace

ReadOptions volume_read_options(const Args& args) {
  ReadOptions o;
  if (auto t = args.get("--transform")) {
    const auto which = parse_nifti_transform(*t);
    if (!which)
      throw Error(FileLoc("command line"),
                  "--transform must be auto, qform or sform, not '" + *t + "'");
    o.transform = *which;
  }
  return o;
}

namespace {

// `fabrica extract VOLUME --mesh`: the isosurface of the selection, as a PLY or OBJ mesh.
int extract_isosurface(const fs::path& input, const fs::path& out, const Args& args, bool quiet) {
  const FileLoc cmd("command line");
  if (args.has("--all-labels")) throw Error(cmd, "--mesh takes one structure, not --all-labels");
  if (std::string e = out.extension().string(); e != ".ply" && e != ".obj")
    throw Error(FileLoc(out), "a mesh is written as .ply or .obj");
  AtomicFile probe(out);  // an unwritable destination fails before the work
  const auto t0 = std::chrono::steady_clock::now();
  Mesh surface;
  Grid grid;
  std::string what;
  if (auto t = args.get("--threshold")) {
    auto [lo, hi] = parse_threshold(*t);
    IntensityVolume v = read_intensity_volume(input, volume_read_options(args));
    grid = v.grid;
    surface = smooth_surface(threshold_mask(v, lo, hi), grid);
    what = "threshold " + *t;
  } else {
    if (!args.has("--label")) throw Error(cmd, "--mesh needs --label or --threshold");
    LabelVolume v = read_label_volume(input, volume_read_options(args));
    if (auto t = args.get("--labels-file")) v.table = read_label_table(*t);
    grid = v.grid;
    Selection sel;
    sel.labels = args.all("--label");
    LabelSets sets;
    auto structures = resolve(sel, v, label_counts(v), sets);
    what = structures.at(0).name;
    std::vector<std::int32_t> storage;
    surface =
        std::move(smooth_surfaces(labels_for(v, structures.at(0).labels, storage), grid, sets)[0]);
  }
  const long smoothing = args.integer("--smooth-mesh", 0);
  if (smoothing < 0 || smoothing > 1000) throw Error(cmd, "--smooth-mesh must be in 0 .. 1000");
  const Mesh m = smoothing > 0 ? smooth_mesh(surface, static_cast<int>(smoothing)) : surface;
  if (const std::size_t left_out = write_mesh(m, out))
    std::fprintf(stderr,
                 "fabrica: warning: %s: %zu triangles left out, each on an edge that already had "
                 "two (the file holds %zu)\n",
                 out.c_str(), left_out, m.triangles.size() - left_out);
  if (!quiet)
    std::printf("%s: %s -> %s (%zu vertices, %zu triangles, %.0f mm^2, %.2f s)\n", input.c_str(),
                what.c_str(), out.c_str(), m.vertices.size(), m.triangles.size(), m.area(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

// `fabrica extract CLOUD`: a point cloud with normals estimated where it has none.
int extract_cloud(const fs::path& input, const fs::path& out, bool quiet) {
  AtomicFile file(out);
  NormalEstimate e;
  const PointSet p = read_point_cloud(input, &e);
  const std::string bytes = ply_bytes(p);
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.commit();
  if (!quiet) {
    std::string dropped;
    if (e.coincident) dropped += std::to_string(e.coincident) + " repeated positions";
    if (e.unoriented)
      dropped += (dropped.empty() ? "" : ", ") + std::to_string(e.unoriented) + " unorientable";
    if (!dropped.empty()) dropped = " (" + dropped + " dropped)";
    std::printf("%s: %zu points  spacing %.3g mm%s -> %s\n", input.c_str(), p.size(), p.spacing,
                dropped.c_str(), out.c_str());
  }
  return 0;
}

// `fabrica extract MESH`: the mesh resampled into points.
int extract_mesh(const fs::path& input, const fs::path& out, const Args& args, bool quiet) {
  const FileLoc cmd("command line");
  for (const char* o : {"--label", "--all-labels", "--threshold", "--labels-file", "--smooth",
                        "--normals", "--no-subvoxel", "--subsample"})
    if (args.has(o))
      throw Error(cmd, std::string(o) + " is for volumes; " + input.string() + " is a mesh");
  if (args.has("--spacing") && args.has("--points"))
    throw Error(cmd, "give --spacing or --points, not both");
  ResampleOptions ro;
  ro.spacing = args.number("--spacing", 0.0);
  if (args.has("--spacing") && !(ro.spacing > 0)) throw Error(cmd, "--spacing must be positive");
  const long points = args.integer("--points", 0);
  if (args.has("--points") && points < 1) throw Error(cmd, "--points must be at least 1");
  ro.points = static_cast<std::size_t>(points);
  const long seed = args.integer("--seed", 0);
  if (seed < 0) throw Error(cmd, "--seed must not be negative");
  ro.seed = static_cast<std::uint64_t>(seed);
  AtomicFile file(out);
  const auto t0 = std::chrono::steady_clock::now();
  MeshRepairs repairs;
  const Mesh mesh = read_mesh(input, &repairs);
  PointSet p;
  try {
    p = resample(mesh, ro);
  } catch (const Error& e) {
    throw Error(FileLoc(input), e.reason());  // the mesh file, not "resample", named
  }
  p.provenance = {"source " + fs::absolute(input).lexically_normal().string(),
                  "structure mesh resampled, seed " + std::to_string(ro.seed), "frame file mm",
                  "normals interpolated from the mesh, sharp edges kept", "version 0.1.0"};
  const std::string bytes = ply_bytes(p);
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.commit();
  if (!quiet) {
    std::printf("%s: %zu vertices, %zu triangles, %.0f mm^2 -> %s\n", input.c_str(),
                mesh.vertices.size(), mesh.triangles.size(), mesh.area(), out.c_str());
    if (repairs.polygons_split || repairs.degenerate_removed || repairs.duplicates_removed)
      std::printf(
          "  repaired: %zu polygons split into triangles, %zu degenerate and %zu repeated "
          "triangles removed\n",
          repairs.polygons_split, repairs.degenerate_removed, repairs.duplicates_removed);
    std::printf("  %zu points  spacing %.3g mm  (%.2f s)\n", p.size(), p.spacing,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 0;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Output of one structure: its points, name, and where they go.
struct Output {
  Structure structure;
  PointSet points;
};

// "<name>.ply", with the label number and then a counter appended while the name is taken.
std::string unique_name(const std::string& base, std::set<std::string>& used, std::int32_t label) {
  std::string name = safe_file_name(base);
  if (used.count(name)) name.append("_").append(std::to_string(label));
  for (int n = 2; used.count(name); ++n)
    name = safe_file_name(base) + "_" + std::to_string(label) + "_" + std::to_string(n);
  used.insert(name);
  return name + ".ply";
}

// Blue noise on a structure's smooth surface; none for a structure with no surface.
PointSet samples(const Mesh& mesh, const Grid& grid, double spacing, long seed, int threads = 0) {
  if (mesh.triangles.empty()) return {};
  return surface_samples(mesh, grid, spacing, static_cast<std::uint64_t>(seed), threads);
}

}  // namespace

int extract_command(int argc, char** argv) {
  Args args;
  args.flag("--help", "-h");
  args.value("--output", "-o");
  args.value("--label", "-l");
  args.flag("--all-labels");
  args.value("--threshold");
  args.value("--labels-file");
  args.value("--smooth");
  args.value("--normals");
  args.flag("--no-subvoxel");
  args.value("--spacing");
  args.value("--subsample");
  args.value("--threads");
  args.value("--points");
  args.flag("--mesh");
  args.value("--smooth-mesh");
  args.value("--seed");
  args.value("--sampling");
  args.value("--transform");
  args.flag("--quiet", "-q");
  args.flag("--verbose", "-v");
  args.parse(argc, argv, 2);
  if (args.has("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const FileLoc cmd("command line");
  if (args.positional().size() != 1)
    throw Error(cmd, "fabrica extract takes one input volume (see --help)");
  const fs::path input = args.positional()[0];
  const auto out_arg = args.get("--output");
  if (!out_arg) throw Error(cmd, "missing -o OUT");
  const fs::path out = *out_arg;
  if (out.empty()) throw Error(cmd, "-o is empty: give the output's file name");
  std::vector<fs::path> inputs = {input};
  if (const auto table = args.get("--labels-file")) inputs.emplace_back(*table);
  check_not_an_input(out, inputs);
  const bool quiet = args.has("--quiet"), verbose = args.has("--verbose") && !quiet;
  if (is_mesh_file(input)) return extract_mesh(input, out, args, quiet);
  if (args.has("--mesh")) return extract_isosurface(input, out, args, quiet);
  if (std::string e = input.extension().string();
      e == ".xyz" || e == ".XYZ" || e == ".ply" || e == ".PLY" || e == ".off" || e == ".OFF")
    return extract_cloud(input, out, quiet);
  const bool all = args.has("--all-labels");
  const auto threshold = args.get("--threshold");
  if (threshold && (all || args.has("--label")))
    throw Error(cmd, "--threshold cannot be combined with --label or --all-labels");
  if (args.has("--spacing") && args.has("--subsample"))
    throw Error(cmd, "give --spacing or --subsample, not both");
  const std::string sampling = args.get("--sampling").value_or("surface");
  if (sampling != "surface" && sampling != "voxels")
    throw Error(cmd, "--sampling must be 'surface' or 'voxels', got '" + sampling + "'");
  const bool voxels = sampling == "voxels";
  for (const char* o : {"--smooth", "--normals", "--no-subvoxel", "--subsample"})
    if (!voxels && args.has(o)) throw Error(cmd, std::string(o) + " is for --sampling voxels");
  if (voxels && args.has("--seed")) throw Error(cmd, "--seed is for --sampling surface");
  const long seed = args.integer("--seed", 0);
  if (seed < 0) throw Error(cmd, "--seed must be >= 0");

  SurfaceOptions options;
  if (auto m = args.get("--normals")) {
    if (*m == "smoothed")
      options.normals = NormalMethod::smoothed;
    else if (*m == "binary")
      options.normals = NormalMethod::binary_gradient;
    else
      throw Error(cmd, "--normals must be 'smoothed' or 'binary', got '" + *m + "'");
  }
  options.smooth_mm = args.number("--smooth", 0.0);
  if (args.has("--smooth") && !(options.smooth_mm > 0))
    throw Error(cmd, "--smooth must be positive");
  options.subvoxel = !args.has("--no-subvoxel");
  options.threads = static_cast<int>(args.integer("--threads", 0));
  if (options.threads < 0) throw Error(cmd, "--threads must be positive");
  const double spacing = args.number("--spacing", 0.0);
  if (args.has("--spacing") && !(spacing > 0)) throw Error(cmd, "--spacing must be positive");
  const long subsample_k = args.integer("--subsample", 0);
  if (args.has("--subsample") && subsample_k < 1)
    throw Error(cmd, "--subsample must be at least 1");

  // Claim the output before any work, so an unwritable destination fails at once.
  std::unique_ptr<AtomicFile> file;
  std::unique_ptr<AtomicFolder> folder;
  if (all)
    folder = std::make_unique<AtomicFolder>(out);
  else
    file = std::make_unique<AtomicFile>(out);

  auto t0 = std::chrono::steady_clock::now();
  ProgressBar reading("reading " + input.filename().string(), !quiet);
  ReadOptions read_options = volume_read_options(args);
  read_options.progress = [&](double f) { reading.update(f); };
  ProgressBar bar("extracting " + input.filename().string(), !quiet);
  options.progress = [&](double f) {
    reading.finish();
    bar.update(f);
  };

  std::vector<Output> outputs;
  Grid grid;
  std::optional<LabelTable> table;  // the labels' names and colours
  if (threshold) {
    auto [lo, hi] = parse_threshold(*threshold);
    IntensityVolume v = read_intensity_volume(input, read_options);
    grid = v.grid;
    double read_s = seconds_since(t0);
    auto mask = threshold_mask(v, lo, hi);
    std::int64_t voxels = 0;
    for (auto m : mask) voxels += m;
    auto t1 = std::chrono::steady_clock::now();
    PointSet p = voxels ? surface_points(mask, v.grid, options)
                        : samples(smooth_surface(mask, v.grid), v.grid, spacing, seed);
    if (options.progress) options.progress(1.0);
    if (verbose) std::fprintf(stderr, "read %.3f s, surface %.3f s\n", read_s, seconds_since(t1));
    outputs.push_back({Structure{"threshold " + *threshold, {}, voxels}, std::move(p)});
  } else {
    LabelVolume v = read_label_volume(input, read_options);
    if (auto t = args.get("--labels-file")) v.table = read_label_table(*t);
    grid = v.grid;
    table = v.table;
    double read_s = seconds_since(t0);
    Selection sel;
    sel.labels = args.all("--label");
    sel.all_labels = all;
    auto counts = label_counts(v);
    LabelSets sets;
    auto structures = resolve(sel, v, counts, sets);
    auto t1 = std::chrono::steady_clock::now();
    std::vector<PointSet> points;
    if (!v.layers.empty()) {
      // Segments that overlap: each layer's together, from the layer's own map; a structure of
      // segments in several layers from its own (labels_for()).
      points.resize(structures.size());
      std::map<std::int64_t, std::vector<std::size_t>> groups;  // by layer; < 0: one structure
      for (std::size_t n = 0; n < structures.size(); ++n) {
        const auto& ls = structures[n].labels;
        const std::int32_t layer = ls.front() / kLayerStride;
        const bool one = std::all_of(ls.begin(), ls.end(),
                                     [&](std::int32_t l) { return l / kLayerStride == layer; });
        groups[one ? layer : -1 - static_cast<std::int64_t>(n)].push_back(n);
      }
      for (const auto& [layer, members] : groups) {
        LabelSets group;
        for (std::size_t m = 0; m < members.size(); ++m)
          for (std::int32_t l : structures[members[m]].labels) group.add(l, static_cast<int>(m));
        std::vector<std::int32_t> storage;
        const std::vector<std::int32_t>& labels =
            layer >= 0 ? v.layers[static_cast<std::size_t>(layer)]
                       : labels_for(v, structures[members.front()].labels, storage);
        std::vector<PointSet> got;
        if (voxels) {
          got = surface_points(labels, v.grid, group, options);
        } else {
          SmoothSurfaceOptions so;
          so.threads = options.threads;
          const std::vector<Mesh> meshes = smooth_surfaces(labels, v.grid, group, so);
          got.resize(meshes.size());
          detail::parallel_pieces(meshes.size(), options.threads, [&](std::size_t k, int) {
            got[k] = samples(meshes[k], v.grid, spacing, seed, meshes.size() > 1 ? 1 : 0);
          });
        }
        for (std::size_t m = 0; m < members.size(); ++m) points[members[m]] = std::move(got[m]);
      }
    } else if (voxels) {
      points = surface_points(v.labels, v.grid, sets, options);
    } else {
      SmoothSurfaceOptions so;
      so.threads = options.threads;
      so.progress = options.progress;
      const std::vector<Mesh> meshes = smooth_surfaces(v.labels, v.grid, sets, so);
      // The meshes spread over the cores, each sampled on one: the same points, sooner.
      points.resize(meshes.size());
      detail::parallel_pieces(meshes.size(), options.threads, [&](std::size_t k, int) {
        points[k] = samples(meshes[k], v.grid, spacing, seed, meshes.size() > 1 ? 1 : 0);
      });
    }
    if (verbose)
      std::fprintf(stderr, "read %.3f s, surface %.3f s for %zu structures\n", read_s,
                   seconds_since(t1), structures.size());
    for (std::size_t n = 0; n < structures.size(); ++n)
      outputs.push_back({std::move(structures[n]), std::move(points[n])});
  }
  bar.finish();

  std::ostringstream method;
  if (!voxels) {
    method << "smooth surface (surface nets, windowed sinc, voxel centres kept), blue noise";
  } else if (options.normals == NormalMethod::binary_gradient) {
    method << "binary mask gradient";
  } else {
    method << "smoothed mask gradient, sigma " << smoothing_sigma_mm(grid, options) << " mm"
           << (options.subvoxel ? ", subvoxel" : "");
  }
  std::set<std::string> used;
  for (auto& o : outputs) {
    if (!voxels)
      ;  // the sample is already at the spacing asked
    else if (spacing > 0)
      o.points = subsample(o.points, spacing);
    else if (subsample_k > 1)
      o.points = subsample(o.points, subsample_k * o.points.spacing);
    std::string labels;
    for (auto l : o.structure.labels) labels += (labels.empty() ? "" : " ") + std::to_string(l);
    o.points.provenance = {
        "source " + fs::absolute(input).lexically_normal().string(),
        "structure " + o.structure.name + (labels.empty() ? "" : " labels " + labels),
        "frame RAS mm", (voxels ? "normals " : "sampling ") + method.str(), "version 0.1.0"};
    if (o.points.empty())
      throw Error(FileLoc(input), "structure " + o.structure.name + " has no surface points");
    // The structure's colour in the label table (its first label's), where the table has one.
    const std::array<std::uint8_t, 3>* colour = table && !o.structure.labels.empty()
                                                    ? table->colour_of(o.structure.labels.front())
                                                    : nullptr;
    const std::string bytes = ply_bytes(o.points, colour);
    if (file) {
      file->stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    } else {
      std::ofstream f(
          folder->staging_path(unique_name(o.structure.name, used, o.structure.labels.front())),
          std::ios::binary);
      f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      f.close();  // a failure to flush shows only now
      if (f.fail()) throw Error(FileLoc(out), "write failed (disk full?)");
    }
  }
  if (file)
    file->commit();
  else
    folder->commit();

  if (!quiet) {
    std::printf("%s: %zu structure%s -> %s\n", input.c_str(), outputs.size(),
                outputs.size() == 1 ? "" : "s", out.c_str());
    for (const auto& o : outputs) {
      Bounds b = o.points.bounds();
      std::printf(
          "  %-28s %9lld voxels %9zu points  spacing %.3g mm  bounds (%.1f, %.1f, %.1f)..(%.1f, "
          "%.1f, %.1f)\n",
          o.structure.name.c_str(), (long long)o.structure.voxels, o.points.size(),
          o.points.spacing, b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
    }
  }
  if (verbose) std::fprintf(stderr, "total %.3f s\n", seconds_since(t0));
  return 0;
}

}  // namespace fabrica::cli
