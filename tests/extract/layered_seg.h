#pragma once
// A layered 3D Slicer segmentation for the tests: the file's writer and the masks it holds.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fabrica::test {

// A layered .seg.nrrd, as 3D Slicer writes one where segments overlap: a 4D file whose first
// axis (kind "list") holds a layer each, SegmentN_Layer and SegmentN_LabelValue placing each
// segment. Here a liver (layer 0, value 1) with a tumour inside it (layer 1, value 1) and a
// vessel beside it (layer 0, value 2), on 0.8 x 0.8 x 2.5 mm voxels.
struct Layered {
  std::vector<std::uint8_t> liver, tumour, vessel;  // the masks written
};
inline Layered write_layered(const std::filesystem::path& file,
                             const std::string& tumour_layer = "1") {
  const int n = 24;
  Layered m;
  m.liver.assign(n * n * n, 0), m.tumour = m.liver, m.vessel = m.liver;
  std::string data(std::size_t(n) * n * n * 2, '\0');
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const std::size_t v = x + n * (y + std::size_t(n) * z);
        auto r2 = [&](double cx, double cy, double cz) {
          return (x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz);
        };
        m.liver[v] = r2(11.5, 11.5, 11.5) < 81;
        m.tumour[v] = r2(13, 11.5, 11.5) < 9;
        m.vessel[v] = !m.liver[v] && (x - 2) * (x - 2) + (y - 2) * (y - 2) < 3;
        data[2 * v] = static_cast<char>(m.liver[v] ? 1 : m.vessel[v] ? 2 : 0);
        data[2 * v + 1] = static_cast<char>(m.tumour[v] ? 1 : 0);
      }
  std::ofstream(file, std::ios::binary)
      << "NRRD0004\ntype: unsigned char\ndimension: 4\nspace: left-posterior-superior\n"
      << "sizes: 2 " << n << " " << n << " " << n << "\n"
      << "space directions: none (0.8,0,0) (0,0.8,0) (0,0,2.5)\n"
      << "kinds: list domain domain domain\nencoding: raw\nspace origin: (-10,-12,-30)\n"
      << "Segment0_Color:=0.866667 0.509804 0.396078\nSegment0_LabelValue:=1\n"
      << "Segment0_Layer:=0\nSegment0_Name:=liver\n"
      << "Segment1_LabelValue:=1\nSegment1_Layer:=" << tumour_layer << "\nSegment1_Name:=tumour\n"
      << "Segment2_LabelValue:=2\nSegment2_Layer:=0\nSegment2_Name:=vessel\n"
      << "\n"
      << data;
  return m;
}

}  // namespace fabrica::test
