// The one translation unit of extract/ that includes OpenMesh.
#include <unistd.h>
// OpenMesh's VectorT leaves its elements uninitialised by design (default construction is
// cheap); GCC 12 with optimisation and AddressSanitizer then reports -Wmaybe-uninitialized
// inside std::construct_at for every property vector OpenMesh grows. Not ours to fix.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Smoother/JacobiLaplaceSmootherT.hh>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string_view>
#include <vector>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/ply.h"

namespace fabrica {
namespace fs = std::filesystem;
namespace {

std::string extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

bool ply_declares_faces(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string line;
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    std::istringstream ls(line);
    std::string word, name;
    long long count = 0;
    ls >> word;
    if (word == "end_header") return false;
    if (word == "element" && (ls >> name >> count) && name == "face" && count > 0) return true;
  }
  return false;
}

}  // namespace

namespace {

// A text OFF file as Geomview defines it (http://www.geomview.org/docs/html/OFF.html):
// [ST][C][N][4]OFF, optional on its own; the vertex, face and edge counts (the edge count may
// be left out); one vertex a line (x y z, then w for 4OFF, then any normal, colour or texture
// numbers, which Fabrica does not use); one face a line (k, k vertex indices, then a colour
// of 0 to 4 numbers); "#" to the end of a line anywhere is a comment.
//
// Read by Fabrica, and the mesh built by OpenMesh's own importer (ImporterT, through which
// OpenMesh's OFF reader builds its meshes). OpenMesh 9.0's reader cannot be given these files:
// it reads by words, not lines, so a comment past the first line or a face colour in plain OFF
// becomes data (a face colour of 255 a face of 255 corners; a long number a count it loops
// on), and it takes the counts on trust to reserve memory. 11 of the 139 OFF files of CGAL's
// demo data have comments or face colours.
struct OffData {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::vector<unsigned>> faces;
  long long declared_faces = -1;  // the header's face count
};

// `header_only`: up to the counts.
OffData read_off(const fs::path& p, bool header_only = false) {
  std::ifstream in(p);
  if (!in) throw Error(FileLoc(p), std::string("cannot open: ") + std::strerror(errno));
  OffData off;
  std::string line;
  int number = 0;
  long long vertices = -1, faces = -1;
  bool header_seen = false, homogeneous = false;
  // A line's words, as numbers: false at the first that is not one.
  auto numbers = [&](std::istringstream& ls, std::vector<double>& out) {
    out.clear();
    for (std::string word; ls >> word;) {
      char* end = nullptr;
      const double x = std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end)
        throw Error(FileLoc(p, number), "\"" + one_line(word.substr(0, 40)) + "\" is not a number");
      out.push_back(x);
    }
  };
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream ls(line);
    if (!header_seen && vertices < 0) {
      std::string first;
      if (!(ls >> first)) continue;
      header_seen = true;
      if (first.find("OFF") != std::string::npos) {
        static const std::regex kMagic("(ST)?C?N?(4)?OFF");
        std::smatch m;
        if (!std::regex_match(first, m, kMagic))
          throw Error(FileLoc(p, number), "unknown OFF header '" + one_line(first) + "'");
        homogeneous = m[2].matched;
        const std::string rest(std::istreambuf_iterator<char>(ls), {});
        if (rest.find("BINARY") != std::string::npos)
          throw Error(FileLoc(p, number),
                      "binary OFF is not supported (text OFF, OBJ, PLY and STL are)");
        ls = std::istringstream(rest);  // the counts may follow on the same line
      } else {
        ls = std::istringstream(line);  // no header keyword: this line holds the counts
      }
    }
    if (vertices < 0) {
      numbers(ls, values);
      if (values.empty()) continue;
      if (values.size() < 2 || values.size() > 3 || values[0] < 0 || values[1] < 0 ||
          values[0] > 2e9 || values[1] > 2e9 || values[0] != std::floor(values[0]) ||
          values[1] != std::floor(values[1]))
        throw Error(FileLoc(p, number), "expected the vertex, face and edge counts");
      vertices = static_cast<long long>(values[0]);
      faces = static_cast<long long>(values[1]);
      off.declared_faces = faces;
      if (header_only) return off;
      continue;
    }
    numbers(ls, values);
    if (values.empty()) continue;
    const long long vertex_lines = static_cast<long long>(off.vertices.size());
    if (vertex_lines < vertices) {
      const std::size_t need = homogeneous ? 4 : 3;
      if (values.size() < need)
        throw Error(FileLoc(p, number), "a vertex needs " + std::to_string(need) +
                                            " coordinates (x y z" + (homogeneous ? " w)" : ")"));
      const double w = homogeneous ? values[3] : 1.0;
      std::array<double, 3> v{values[0] / w, values[1] / w, values[2] / w};
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        throw Error(FileLoc(p, number),
                    "vertex " + std::to_string(vertex_lines) + " has a non-finite coordinate");
      off.vertices.push_back(v);
      continue;
    }
    const long long face = static_cast<long long>(off.faces.size());
    if (face >= faces) continue;  // what follows the faces (an edge list) is not read
    const double k = values[0];
    if (k < 3 || k > static_cast<double>(vertices) || k != std::floor(k))
      throw Error(FileLoc(p, number), "a face needs a corner count from 3 to the " +
                                          std::to_string(vertices) + " vertices");
    const std::size_t corners = static_cast<std::size_t>(k);
    if (values.size() > 1 + corners + 4)
      throw Error(FileLoc(p, number), "face " + std::to_string(face) + " has " +
                                          std::to_string(values.size() - 1 - corners) +
                                          " numbers after its " + std::to_string(corners) +
                                          " corners (a colour has at most 4)");
    std::vector<unsigned> f(corners);
    for (std::size_t j = 0; j < corners; ++j) {
      const double i = j + 1 < values.size() ? values[j + 1] : -1;
      if (!(i >= 0 && i < static_cast<double>(vertices) && i == std::floor(i)))
        throw Error(FileLoc(p, number), "face " + std::to_string(face) + ": corner " +
                                            std::to_string(j) + " is not a vertex index in [0, " +
                                            std::to_string(vertices) + ")");
      f[j] = static_cast<unsigned>(i);
    }
    off.faces.push_back(std::move(f));
  }
  if (vertices < 0) throw Error(FileLoc(p), "no vertex and face counts (an empty OFF file?)");
  if (static_cast<long long>(off.vertices.size()) < vertices)
    throw Error(FileLoc(p), "the header declares " + std::to_string(vertices) + " vertices but " +
                                std::to_string(off.vertices.size()) + " follow (truncated)");
  if (static_cast<long long>(off.faces.size()) < faces)
    throw Error(FileLoc(p), "the header declares " + std::to_string(faces) + " faces but " +
                                std::to_string(off.faces.size()) + " follow (truncated)");
  return off;
}

// The faces an OBJ file lists ("f" lines).
long long obj_declared_faces(const fs::path& p) {
  std::ifstream in(p);
  long long n = 0;
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(" \t");
    n += first != std::string::npos && line.compare(first, 2, "f ") == 0;
  }
  return n;
}

}  // namespace

namespace {

// OpenMesh's PLY reader loops for ever on a header with no end_header, and takes element counts
// on trust: the header is checked first (magic, format, keywords, end_header), and each count
// against the file's size (every element takes at least a byte), so that no count can ask for
// more memory than the file could fill.
void check_ply_header(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  std::string line;
  auto fail = [&](int n, const std::string& why) { return Error(FileLoc(p, n), why); };
  long long elements = 0;
  bool format = false, have_element = false;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != "ply") throw fail(1, "not a PLY file (no 'ply' magic)");
      continue;
    }
    if (n > 10000) throw fail(n, "PLY header has no end_header in its first 10000 lines");
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "end_header") {
      if (!format) throw fail(n, "PLY header has no format line");
      return;
    }
    if (word == "format") {
      std::string kind, version, extra;
      ls >> kind >> version;
      if ((kind != "ascii" && kind != "binary_little_endian" && kind != "binary_big_endian") ||
          version != "1.0" || (ls >> extra))
        throw fail(n, "unknown PLY format '" + one_line(line) + "'");
      format = true;
    } else if (word == "element") {
      std::string name, extra;
      long long count = -1;
      if (!(ls >> name >> count) || count < 0 || (ls >> extra))
        throw fail(n, "element needs a name and a non-negative count");
      // Checked before the sum, which cannot then overflow: the file's size bounds it.
      if (ec || static_cast<unsigned long long>(count) > size - elements)
        throw fail(n, "header declares " + std::to_string(count) + " more elements (" +
                          std::to_string(elements) + " so far), more than a file of " +
                          std::to_string(size) + " bytes can hold");
      elements += count;
      have_element = true;
    } else if (word == "property") {
      // OpenMesh's reader loops for ever on a type it does not know, and crashes on a property
      // that belongs to no element.
      if (!have_element) throw fail(n, "property before any element");
      static const std::regex kType(
          "(u?char|u?short|u?int|float|double|u?int(8|16|32)|float(32|64))");
      std::string type, count_type, item_type, prop, extra;
      ls >> type;
      const bool ok = type == "list" ? (ls >> count_type >> item_type >> prop) &&
                                           std::regex_match(count_type, kType) &&
                                           std::regex_match(item_type, kType)
                                     : (ls >> prop) && std::regex_match(type, kType);
      if (!ok || (ls >> extra)) throw fail(n, "malformed property '" + one_line(line) + "'");
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      throw fail(n, "unknown PLY header keyword '" + one_line(word.substr(0, 40)) +
                        "' (no end_header before the data?)");
    }
  }
  throw fail(0, "PLY header ends without end_header");
}

// OpenMesh's OBJ reader asserts (aborting the process) on a face whose corners do not parse, and
// reads an index past the vertices read so far as garbage: each face line is checked first, read
// as OpenMesh 9.0 reads it. A line is one line of the file (a '\' at its end continues nothing:
// the next line is a line of its own); trimmed of spaces, tabs and line ends, it is skipped when
// empty or when it starts with '#' or other white space. On a face line every word with a '/' is
// a corner, v/t, v//n or v/t/n, and so is every word that starts as a number (OpenMesh reads its
// leading digits); other words (a trailing "# comment") OpenMesh passes over. v is a vertex
// index, 1-based, or negative counting back.
void check_obj(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  long long vertices = 0;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || line[first] == '#' ||
        std::isspace(static_cast<unsigned char>(line[first])))
      continue;
    std::istringstream ls(line.substr(first));
    std::string word;
    if (!(ls >> word)) continue;
    if (word == "v") {
      ++vertices;
    } else if (word == "f") {
      int corners = 0;
      for (std::string c; ls >> c;) {
        const unsigned char lead = static_cast<unsigned char>(c[0]);
        if (c.find('/') == std::string::npos && !std::isdigit(lead) && lead != '-' && lead != '+')
          continue;  // not a corner to OpenMesh either
        ++corners;
        // v, then at most two "/" each followed by an optional (signed) index.
        const char* s = c.c_str();
        auto index = [&](bool required) {
          const char* start = s;
          if (*s == '-') ++s;
          const char* digits = s;
          while (*s >= '0' && *s <= '9') ++s;
          return s > digits || (!required && s == start);
        };
        bool ok = index(true);
        const std::string v(c.c_str(), s);
        for (int slash = 0; ok && *s == '/' && slash < 2; ++slash) ++s, ok = index(false);
        if (!ok || *s)
          throw Error(FileLoc(p, n), "face corner '" + one_line(c.substr(0, 40)) +
                                         "' is not v, v/t, v//n or v/t/n");
        errno = 0;
        const long long i = std::strtoll(v.c_str(), nullptr, 10);
        if (errno == ERANGE || i == 0 || i > vertices || i < -vertices)
          throw Error(FileLoc(p, n), "face corner " + v.substr(0, 40) + " names no vertex (" +
                                         std::to_string(vertices) + " so far)");
      }
      if (corners < 3) throw Error(FileLoc(p, n), "a face needs at least three corners");
    }
  }
}

using Poly = OpenMesh::PolyMesh_ArrayKernelT<>;

// The file as an OpenMesh polygon mesh, after Fabrica's checks: OFF read by Fabrica and built by
// OpenMesh's importer, the other formats read by OpenMesh once their checks pass.
// With `normals`, the vertex normals of a PLY or OBJ that has them are read too, and *normals
// says whether there were.
void load_poly(const fs::path& path, Poly& mesh, bool* normals = nullptr) {
  if (normals) *normals = false;
  check_input_file(path);
  // OpenMesh reports problems on its own streams; Fabrica reports one line of its own.
  omerr().disable();
  omlog().disable();
  const std::string ext = extension(path);
  if (ext == ".off") {
    const OffData off = read_off(path);
    OpenMesh::IO::ImporterT<Poly> importer(mesh);
    importer.prepare();
    for (const auto& p : off.vertices) importer.add_vertex(OpenMesh::Vec3d(p[0], p[1], p[2]));
    OpenMesh::IO::BaseImporter::VHandles corners;
    for (const auto& f : off.faces) {
      corners.clear();
      for (unsigned i : f) corners.push_back(OpenMesh::VertexHandle(static_cast<int>(i)));
      importer.add_face(corners);  // a face OpenMesh cannot attach gets copies of its vertices
    }
    importer.finish();
  } else {
    if (ext == ".ply") {
      check_ply_header(path);  // what OpenMesh's reader needs of the header
      check_ply(path);         // and of the data: OpenMesh loops on an ascii value that is not one
    }
    if (ext == ".obj") check_obj(path);
    OpenMesh::IO::Options options;
    if (normals) {
      mesh.request_vertex_normals();
      options += OpenMesh::IO::Options::VertexNormal;
    }
    if (!OpenMesh::IO::read_mesh(mesh, path.string(), options))
      throw Error(FileLoc(path),
                  "cannot read as a mesh (OBJ, OFF, PLY or STL): malformed or unsupported");
    if (normals) *normals = options.vertex_has_normal();
  }
  // OpenMesh's readers are lenient: a truncated or garbled file reads as a mesh with
  // vertices and no faces. Such a file is not a mesh Fabrica can use.
  if (mesh.n_faces() == 0)
    throw Error(FileLoc(path), "no faces read (" + std::to_string(mesh.n_vertices()) +
                                   " vertices): malformed, or not a mesh");
}

}  // namespace

bool is_mesh_file(const fs::path& path) {
  const std::string e = extension(path);
  if (e == ".obj" || e == ".stl") return true;
  if (e == ".off") {  // no faces: a point set (CGAL's demo kitten.off); unreadable: read_mesh says
    try {
      return read_off(path, true).declared_faces != 0;
    } catch (const Error&) {
      return true;
    }
  }
  return e == ".ply" && ply_declares_faces(path);
}

std::vector<glm::dvec3> read_off_vertices(const fs::path& path) {
  check_input_file(path);
  const OffData off = read_off(path);
  std::vector<glm::dvec3> out;
  out.reserve(off.vertices.size());
  for (const auto& v : off.vertices) out.emplace_back(v[0], v[1], v[2]);
  return out;
}

MeshInfo read_mesh_info(const fs::path& path) {
  Poly mesh;
  load_poly(path, mesh);
  MeshInfo info;
  info.vertices = mesh.n_vertices();
  info.faces = mesh.n_faces();
  info.edges = mesh.n_edges();
  for (auto f : mesh.faces()) info.triangles += mesh.valence(f) == 3;
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    info.bounds.add(glm::vec3(p[0], p[1], p[2]));
  }
  return info;
}

namespace {

// Whether the file's header (PLY) or its first comment lines (OBJ) hold kSmoothMark.
bool marked_smooth(const fs::path& path) {
  const std::string ext = extension(path);
  if (ext != ".ply" && ext != ".obj") return false;
  std::ifstream in(path, std::ios::binary);
  const std::string ply = std::string("comment ") + kSmoothMark,
                    obj = std::string("# ") + kSmoothMark;
  std::string line;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == (ext == ".ply" ? ply : obj)) return true;
    if (ext == ".ply" ? line == "end_header" : !line.empty() && line[0] != '#') return false;
  }
  return false;
}

}  // namespace

Mesh read_mesh(const fs::path& path, MeshRepairs* repairs) {
  Poly in;
  const bool smooth = marked_smooth(path);
  bool normals = false;
  load_poly(path, in, smooth ? &normals : nullptr);
  if (extension(path) == ".obj") {
    const long long listed = obj_declared_faces(path);
    if (listed > static_cast<long long>(in.n_faces()))
      throw Error(FileLoc(path), std::to_string(listed) + " faces are listed but " +
                                     std::to_string(in.n_faces()) +
                                     " could be read (a bad vertex index?)");
  }
  MeshRepairs r;
  Mesh m;
  // Vertices welded by position: OpenMesh copies the vertices of faces it cannot attach, and an
  // STL file repeats them per triangle; after welding, every check below sees the surface.
  std::map<std::array<float, 3>, std::uint32_t> welded;
  std::vector<std::uint32_t> index_of(in.n_vertices());
  for (auto v : in.vertices()) {
    const auto& p = in.point(v);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error(FileLoc(path),
                  "vertex " + std::to_string(v.idx()) + " has a non-finite coordinate");
    const std::array<float, 3> key{p[0], p[1], p[2]};
    auto [it, fresh] = welded.emplace(key, static_cast<std::uint32_t>(m.vertices.size()));
    if (fresh) {
      m.vertices.emplace_back(p[0], p[1], p[2]);
      if (normals) {
        const auto& n = in.normal(v);
        const glm::dvec3 d(n[0], n[1], n[2]);
        const double l = glm::length(d);
        if (std::isfinite(l) && l > 0)
          m.normals.emplace_back(d / l);
        else
          normals = false;  // one unusable: the faces' normals for all
      }
    }
    index_of[v.idx()] = it->second;
  }
  if (!normals) m.normals.clear();
  std::vector<std::uint8_t> used(m.vertices.size(), 0);
  std::map<std::array<std::uint32_t, 3>, std::size_t> seen;
  for (auto f : in.faces()) {
    std::vector<std::uint32_t> ids;
    for (auto v : in.fv_range(f)) ids.push_back(index_of[v.idx()]);
    if (ids.size() > 3) ++r.polygons_split;
    for (std::size_t k = 1; k + 1 < ids.size(); ++k) {
      const std::array<std::uint32_t, 3> t{ids[0], ids[k], ids[k + 1]};
      const glm::dvec3 a(m.vertices[t[0]]), b(m.vertices[t[1]]), c(m.vertices[t[2]]);
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
          glm::length(glm::cross(b - a, c - a)) <= 1e-12 * glm::dot(b - a, b - a)) {
        ++r.degenerate_removed;
        continue;
      }
      std::array<std::uint32_t, 3> key = t;
      std::sort(key.begin(), key.end());
      if (!seen.emplace(key, m.triangles.size()).second) {
        ++r.duplicates_removed;
        continue;
      }
      m.triangles.push_back(t);
      for (auto v : t) used[v] = 1;
    }
  }
  if (m.triangles.empty()) throw Error(FileLoc(path), "no triangle with an area is left");
  // Each edge is crossed at most once each way, by at most two triangles.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> directed;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> sides;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
      auto [it, fresh] = directed.emplace(std::pair{a, b}, t);
      if (++sides[std::minmax(a, b)] > 2)
        throw Error(FileLoc(path), "edge " + std::to_string(a) + "-" + std::to_string(b) +
                                       " has more than two triangles: not a manifold");
      if (!fresh)
        throw Error(FileLoc(path), "triangles " + std::to_string(it->second) + " and " +
                                       std::to_string(t) + " are wound inconsistently (edge " +
                                       std::to_string(a) + "-" + std::to_string(b) + ")");
    }
  for (auto u : used) r.unused_vertices += !u;
  m.smooth = smooth;
  if (repairs) *repairs = r;
  return m;
}

std::size_t write_mesh(const Mesh& mesh, const fs::path& path) {
  const std::string ext = extension(path);
  if (ext != ".ply" && ext != ".obj")
    throw Error(FileLoc(path), "a mesh is written as .ply or .obj");
  // OpenMesh reports a face it cannot attach on its own stream (counted here); so do its writers.
  omerr().disable();
  omout().disable();
  omlog().disable();
  using Tri = OpenMesh::PolyMesh_ArrayKernelT<>;
  Tri out;
  std::vector<Tri::VertexHandle> v;
  v.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) v.push_back(out.add_vertex(Tri::Point(p.x, p.y, p.z)));
  std::size_t left_out = 0;
  for (const auto& t : mesh.triangles)
    left_out += !out.add_face(v[t[0]], v[t[1]], v[t[2]]).is_valid();
  // Through an AtomicFile's stream: a write that fails (a full disk) is an error, not a file cut
  // short, and the old file stays.
  AtomicFile file(path);
  OpenMesh::IO::Options options;
  if (ext == ".ply") options += OpenMesh::IO::Options::Binary;
  if (mesh.normals.size() == mesh.vertices.size() && !mesh.vertices.empty()) {
    // The mesh's own normals: nx ny nz on each PLY vertex, vn lines in an OBJ.
    out.request_vertex_normals();
    for (std::size_t k = 0; k < v.size(); ++k) {
      const auto& n = mesh.normals[k];
      out.set_normal(v[k], Tri::Normal(n.x, n.y, n.z));
    }
    options += OpenMesh::IO::Options::VertexNormal;
  }
  if (!mesh.smooth) {
    if (!OpenMesh::IO::write_mesh(out, file.stream(), ext, options))
      throw Error(FileLoc(path), "cannot write");
  } else {
    // A smooth surface says so in the file (kSmoothMark), which OpenMesh's writers cannot: its
    // text goes after the PLY header's format line, or before the OBJ's first line.
    std::ostringstream text;
    if (!OpenMesh::IO::write_mesh(out, text, ext, options))
      throw Error(FileLoc(path), "cannot write");
    const std::string s = std::move(text).str();
    std::size_t at = 0;
    if (ext == ".ply") {
      const std::size_t format = s.find("\nformat ");
      at = format == std::string::npos ? std::string::npos : s.find('\n', format + 1);
      if (at == std::string::npos) throw Error(FileLoc(path), "cannot write: no PLY format line");
      ++at;
    }
    file.stream() << std::string_view(s).substr(0, at) << (ext == ".ply" ? "comment " : "# ")
                  << kSmoothMark << '\n'
                  << std::string_view(s).substr(at);
  }
  file.commit();
  return left_out;
}

Mesh smooth_mesh(const Mesh& mesh, int iterations) {
  if (iterations <= 0) return mesh;
  using Tri = OpenMesh::TriMesh_ArrayKernelT<>;
  Tri tri;
  std::vector<Tri::VertexHandle> v;
  v.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) v.push_back(tri.add_vertex(Tri::Point(p.x, p.y, p.z)));
  for (const auto& t : mesh.triangles) tri.add_face(v[t[0]], v[t[1]], v[t[2]]);
  tri.request_vertex_normals();
  tri.request_face_normals();
  tri.update_normals();
  OpenMesh::Smoother::JacobiLaplaceSmootherT<Tri> smoother(tri);
  smoother.initialize(OpenMesh::Smoother::JacobiLaplaceSmootherT<Tri>::Tangential_and_Normal,
                      OpenMesh::Smoother::JacobiLaplaceSmootherT<Tri>::C1);
  smoother.smooth(static_cast<unsigned>(iterations));
  Mesh out = mesh;
  out.normals.clear();  // the faces' now
  for (auto vh : tri.vertices()) {
    const auto& p = tri.point(vh);
    out.vertices[static_cast<std::size_t>(vh.idx())] = glm::vec3(p[0], p[1], p[2]);
  }
  return out;
}

}  // namespace fabrica
