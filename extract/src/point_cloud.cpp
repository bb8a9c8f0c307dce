// The one translation unit of extract/ with CGAL's point set processing (and Eigen, which its
// jet fitting needs).
#include <CGAL/IO/read_points.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <glm/geometric.hpp>
#include <iostream>
#include <numeric>
#include <regex>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "fabrica/extract/point_cloud.h"
#include "fabrica/illustrate/files.h"

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/ply.h"

namespace fabrica {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Vector = K::Vector_3;
using PointWithNormal = std::pair<Point, Vector>;
using PointMap = CGAL::First_of_pair_property_map<PointWithNormal>;
using NormalMap = CGAL::Second_of_pair_property_map<PointWithNormal>;

}  // namespace

PointSet estimate_normals(PointSet in, NormalEstimate& o) {
  const int k = std::max(3, o.neighbours);
  if (in.size() < static_cast<std::size_t>(k) + 1)
    throw Error(FileLoc("point cloud"), "needs at least " + std::to_string(k + 1) +
                                            " points to estimate normals, has " +
                                            std::to_string(in.size()));
  for (const auto& p : in.positions) {
    // Beyond a thousand kilometres CGAL's jet fit (Eigen's SVD) overflows and crashes.
    if (!(std::abs(p.x) <= 1e9f) || !(std::abs(p.y) <= 1e9f) || !(std::abs(p.z) <= 1e9f))
      throw Error(FileLoc("point cloud"),
                  "a point has a coordinate that is not finite or beyond 1e9 mm");
  }
  // The first of each run of coincident points is kept, in the input's order: k + 1 copies of
  // one position give the jet fit a zero-sized neighbourhood (a matrix of infinities that Eigen
  // 3.4's JacobiSVD leaves half-initialised, and CGAL then reads out of bounds).
  const auto key = [&](std::size_t i) {
    const glm::vec3& p = in.positions[i];
    return std::tuple(p.x, p.y, p.z);
  };
  std::vector<std::size_t> order(in.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<char> repeat(in.size(), 0);
  for (std::size_t j = 1; j < order.size(); ++j)
    repeat[order[j]] = key(order[j]) == key(order[j - 1]);
  o.coincident = static_cast<std::size_t>(std::count(repeat.begin(), repeat.end(), 1));
  std::vector<PointWithNormal> pts;
  pts.reserve(in.size() - o.coincident);
  for (std::size_t i = 0; i < in.size(); ++i)
    if (!repeat[i]) {
      const glm::vec3& p = in.positions[i];
      pts.push_back({Point(p.x, p.y, p.z), Vector(0, 0, 0)});
    }
  if (pts.size() < static_cast<std::size_t>(k) + 1)
    throw Error(FileLoc("point cloud"), "needs at least " + std::to_string(k + 1) +
                                            " distinct points to estimate normals, has " +
                                            std::to_string(pts.size()) + " (" +
                                            std::to_string(o.coincident) + " repeat a position)");
  const auto params = CGAL::parameters::point_map(PointMap()).normal_map(NormalMap());
  CGAL::jet_estimate_normals<CGAL::Sequential_tag>(pts, k, params);
  const auto unoriented_begin = CGAL::mst_orient_normals(pts, k, params);
  o.unoriented = static_cast<std::size_t>(std::distance(unoriented_begin, pts.end()));
  pts.erase(unoriented_begin, pts.end());
  // Outward: the farthest point from the centroid must face away from it.
  glm::dvec3 centroid(0);
  for (const auto& p : pts) centroid += glm::dvec3(p.first.x(), p.first.y(), p.first.z());
  centroid /= double(pts.size());
  std::size_t far = 0;
  double far_d = -1;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const glm::dvec3 x(pts[i].first.x(), pts[i].first.y(), pts[i].first.z());
    if (const double d = glm::length(x - centroid); d > far_d) far_d = d, far = i;
  }
  const glm::dvec3 xf(pts[far].first.x(), pts[far].first.y(), pts[far].first.z());
  const glm::dvec3 nf(pts[far].second.x(), pts[far].second.y(), pts[far].second.z());
  const double sign = glm::dot(nf, xf - centroid) < 0 ? -1.0 : 1.0;
  PointSet out;
  out.provenance = in.provenance;
  for (const auto& [p, n] : pts) {
    out.positions.emplace_back(p.x(), p.y(), p.z());
    out.normals.emplace_back(glm::normalize(sign * glm::dvec3(n.x(), n.y(), n.z())));
  }
  out.spacing =
      static_cast<float>(CGAL::compute_average_spacing<CGAL::Sequential_tag>(pts, 6, params));
  return out;
}

PointSet read_point_cloud(const std::filesystem::path& path, NormalEstimate* estimate) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  PointSet p;
  check_input_file(path);
  if (ext == ".xyz") {
    std::vector<PointWithNormal> pts;
    // CGAL's reader says what is wrong on std::cerr ("Error line 2 of file (expected point
    // coordinates)"): taken into Fabrica's one line instead.
    std::ostringstream said;
    bool read = false;
    {
      struct Swap {
        std::streambuf* old;
        ~Swap() { std::cerr.rdbuf(old); }
      } swap{std::cerr.rdbuf(said.rdbuf())};
      read = CGAL::IO::read_XYZ(path.string(), std::back_inserter(pts),
                                CGAL::parameters::point_map(PointMap()).normal_map(NormalMap()));
    }
    if (!read) {
      std::smatch m;
      const std::string text = said.str();
      static const std::regex kLine("line ([0-9]+)[^(]*\\(([^)]*)\\)");
      if (std::regex_search(text, m, kLine))
        throw Error(
            FileLoc(path, static_cast<int>(std::min(std::strtoll(m[1].str().c_str(), nullptr, 10),
                                                    2000000000LL))),
            m[2].str() + " (XYZ: x y z [nx ny nz] per line)");
      throw Error(FileLoc(path), "cannot read as XYZ points (x y z [nx ny nz] per line)");
    }
    bool normals = false;
    for (const auto& [q, n] : pts) {
      // Finite and within a thousand kilometres: beyond that CGAL's jet fit (Eigen's SVD)
      // overflows and crashes.
      if (!(std::abs(q.x()) <= 1e9) || !(std::abs(q.y()) <= 1e9) || !(std::abs(q.z()) <= 1e9))
        throw Error(FileLoc(path), "a point has a coordinate that is not finite or beyond 1e9 mm");
      normals |= n.squared_length() > 0;
    }
    for (const auto& [q, n] : pts) {
      p.positions.emplace_back(q.x(), q.y(), q.z());
      if (!normals) continue;
      const glm::dvec3 d(n.x(), n.y(), n.z());
      const double len = glm::length(d);
      if (!(len > 0) || !std::isfinite(len))
        throw Error(FileLoc(path),
                    "point " + std::to_string(p.normals.size()) + ": normal is zero or not finite");
      p.normals.emplace_back(d / len);
    }
    if (p.empty()) throw Error(FileLoc(path), "no points");
  } else if (ext == ".off") {
    // An OFF without faces: its vertices, finite as read_off_vertices() checks; their range is
    // estimate_normals()'s to check, as for a PLY without normals.
    for (const glm::dvec3& v : read_off_vertices(path)) p.positions.emplace_back(v);
    if (p.empty()) throw Error(FileLoc(path), "no points");
  } else {
    p = read_ply(path);
  }
  p.provenance.push_back("source " + std::filesystem::absolute(path).lexically_normal().string());
  if (!p.normals.empty()) {
    // Normals given but no spacing (an XYZ file, a PLY from another program): CGAL's average
    // distance to the six nearest, as for estimated normals, so that disks are sized to it.
    if (!(p.spacing > 0) && p.size() > 6) {
      std::vector<Point> pts;
      pts.reserve(p.size());
      for (const auto& x : p.positions) pts.emplace_back(x.x, x.y, x.z);
      p.spacing = static_cast<float>(CGAL::compute_average_spacing<CGAL::Sequential_tag>(pts, 6));
      p.provenance.push_back("average spacing estimated (CGAL, 6 neighbours)");
    }
    return p;
  }
  NormalEstimate local;
  NormalEstimate& e = estimate ? *estimate : local;
  try {
    p = estimate_normals(std::move(p), e);
  } catch (const Error& err) {
    throw Error(FileLoc(path), err.reason());
  }
  p.provenance.push_back("normals estimated (CGAL jet fitting, k = " +
                         std::to_string(e.neighbours) + ", MST orientation)");
  return p;
}

}  // namespace fabrica
