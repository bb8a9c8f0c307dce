// Volume to mesh: ITK's marching cubes on a binary mask (itk::BinaryMask3DMeshSource). The one
// translation unit of extract/ with ITK's mesh headers.
#include <itkBinaryMask3DMeshSource.h>
#include <itkImage.h>
#include <itkMesh.h>
#include <itkTriangleCell.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <glm/geometric.hpp>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {
namespace {

// The first byte of [p, end) that is not 0, or end: eight bytes at a time.
const std::uint8_t* first_set(const std::uint8_t* p, const std::uint8_t* end) {
  for (; end - p >= 8; p += 8) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    if (w) break;
  }
  while (p < end && !*p) ++p;
  return p;
}

}  // namespace

Mesh isosurface(const std::vector<std::uint8_t>& mask, const Grid& grid) {
  using Image = itk::Image<unsigned char, 3>;
  using ItkMesh = itk::Mesh<double, 3>;
  if (mask.size() != static_cast<std::size_t>(grid.voxels()))
    throw Error(FileLoc("isosurface"), "mask and grid differ in size");
  // The selection's bounding box with one voxel of background all round (so that a structure
  // touching the volume's edge closes), in index space (spacing 1, no origin); placed in the
  // world below. A small structure in a large volume costs only its box.
  // Row by row: the first and last set voxel of each row found by a scan of its bytes.
  const std::int64_t nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  std::array<std::int64_t, 3> lo{nx, ny, nz}, hi{-1, -1, -1};
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j) {
      const std::uint8_t* row = mask.data() + static_cast<std::size_t>(nx * (j + ny * k));
      const std::uint8_t* first = first_set(row, row + nx);
      if (first == row + nx) continue;
      const std::uint8_t* last = row + nx - 1;
      while (!*last) --last;
      lo[0] = std::min<std::int64_t>(lo[0], first - row);
      hi[0] = std::max<std::int64_t>(hi[0], last - row);
      lo[1] = std::min(lo[1], j), hi[1] = std::max(hi[1], j);
      lo[2] = std::min(lo[2], k), hi[2] = std::max(hi[2], k);
    }
  if (hi[0] < 0) throw Error(FileLoc("isosurface"), "the selection is empty");
  auto image = Image::New();
  Image::SizeType size;
  for (int a = 0; a < 3; ++a) size[a] = static_cast<Image::SizeValueType>(hi[a] - lo[a] + 3);
  image->SetRegions(Image::RegionType(size));
  image->Allocate();
  image->FillBuffer(0);
  // The box's rows copied into the image's buffer (x fastest, as the mask), set voxels as 1.
  unsigned char* buffer = image->GetBufferPointer();
  const std::int64_t sx = hi[0] - lo[0] + 3, sy = hi[1] - lo[1] + 3;
  for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j) {
      const std::uint8_t* row = mask.data() + static_cast<std::size_t>(lo[0] + nx * (j + ny * k));
      unsigned char* to =
          buffer + static_cast<std::size_t>(1 + sx * ((j - lo[1] + 1) + sy * (k - lo[2] + 1)));
      for (std::int64_t i = 0; i <= hi[0] - lo[0]; ++i) to[i] = row[i] ? 1 : 0;
    }
  auto mc = itk::BinaryMask3DMeshSource<Image, ItkMesh>::New();
  mc->SetInput(image);
  mc->SetObjectValue(1);
  mc->Update();
  const ItkMesh* out = mc->GetOutput();
  Mesh m;
  m.vertices.reserve(out->GetNumberOfPoints());
  for (auto it = out->GetPoints()->Begin(); it != out->GetPoints()->End(); ++it) {
    const auto& p = it.Value();
    m.vertices.emplace_back(
        grid.world(glm::dvec3(p[0] - 1 + lo[0], p[1] - 1 + lo[1], p[2] - 1 + lo[2])));
  }
  for (auto it = out->GetCells()->Begin(); it != out->GetCells()->End(); ++it) {
    const auto* cell = it.Value();
    if (cell->GetNumberOfPoints() != 3) continue;
    auto ids = cell->PointIdsBegin();
    m.triangles.push_back({static_cast<std::uint32_t>(ids[0]), static_cast<std::uint32_t>(ids[1]),
                           static_cast<std::uint32_t>(ids[2])});
  }
  // Outward: a closed surface wound inward (negative signed volume) is turned round; a grid with
  // a mirroring direction matrix flips the winding too.
  double volume = 0;
  for (const auto& t : m.triangles)
    volume += glm::dot(glm::dvec3(m.vertices[t[0]]),
                       glm::cross(glm::dvec3(m.vertices[t[1]]), glm::dvec3(m.vertices[t[2]])));
  if (volume < 0)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

}  // namespace fabrica
