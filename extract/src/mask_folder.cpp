#include "mask_folder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <string>

#include "fabrica/illustrate/errors.h"

namespace fabrica::detail {
namespace fs = std::filesystem;
namespace {

bool is_volume_name(const fs::path& p) {
  std::string n = p.filename().string();
  for (auto& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* e : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".mgh", ".mgz"}) {
    const std::string ext = e;
    if (n.size() > ext.size() && n.compare(n.size() - ext.size(), ext.size(), ext) == 0)
      return true;
  }
  return false;
}

// The same grid to a hundredth of a micrometre at the far corner.
bool same_grid(const Grid& a, const Grid& b) {
  if (a.size != b.size) return false;
  const glm::dvec3 far(double(a.size[0] - 1), double(a.size[1] - 1), double(a.size[2] - 1));
  return glm::length(a.world(glm::dvec3(0)) - b.world(glm::dvec3(0))) < 1e-5 &&
         glm::length(a.world(far) - b.world(far)) < 1e-5;
}

}  // namespace

std::vector<fs::path> mask_files(const fs::path& folder) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return out;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    std::error_code e2;
    if (entry.is_regular_file(e2) && is_volume_name(entry.path())) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

LabelVolume read_mask_folder(const fs::path& folder, const std::vector<fs::path>& files,
                             const ReadOptions& options,
                             LabelVolume (*read)(const fs::path&, const ReadOptions&)) {
  LabelVolume out;
  out.path = folder;
  LabelTable table;
  table.source = folder;
  std::int64_t shared = 0;
  ReadOptions each = options;
  each.progress = nullptr;
  for (std::size_t n = 0; n < files.size(); ++n) {
    const LabelVolume mask = read(files[n], each);
    const auto label = static_cast<std::int32_t>(n + 1);
    if (n == 0) {
      out.grid = mask.grid;
      out.labels.assign(mask.labels.size(), 0);
    } else if (!same_grid(mask.grid, out.grid)) {
      throw Error(FileLoc(files[n]), "its grid differs from that of " +
                                         files[0].filename().string() +
                                         ", the folder's first mask: the masks of a folder must "
                                         "share one grid");
    }
    std::int32_t value = 0;
    for (std::size_t v = 0; v < mask.labels.size(); ++v) {
      const std::int32_t x = mask.labels[v];
      if (x == 0) continue;
      if (value == 0) value = x;
      if (x != value)
        throw Error(FileLoc(files[n]), "not a mask: it holds labels " + std::to_string(value) +
                                           " and " + std::to_string(x) +
                                           " (a folder holds one structure a file)");
      if (out.labels[v] != 0)
        ++shared;
      else
        out.labels[v] = label;
    }
    table.names[label] = volume_stem(files[n]);
    if (options.progress) options.progress(double(n + 1) / double(files.size()));
  }
  if (shared > 0) {
    const std::string line = "warning: " + folder.string() + ": " + std::to_string(shared) +
                             " voxels lie in more than one mask; each is kept in the first "
                             "(by file name)";
    if (options.warning)
      options.warning(line);
    else
      std::fprintf(stderr, "%s\n", line.c_str());
  }
  out.table = std::move(table);
  return out;
}

}  // namespace fabrica::detail
