#include "fabrica/exporters/vector.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <libxml/parser.h>
#include <libxml/tree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <map>
#include <memory>
#include <unordered_set>

#include "common.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/parallel.h"
#include "fabrica/illustrate/polygons.h"
#include "fabrica/illustrate/strings.h"

namespace fabrica::vector {
namespace fs = std::filesystem;
namespace {

// A disk as it is drawn: the ellipse centre and the images of its two radii, in pixels.
struct Ellipse {
  const Disk* disk = nullptr;
  double depth = 0;
  glm::dvec2 c{0}, ja{0}, jb{0};
};

bool project_ellipse(const Disk& d, const Camera& camera, const Viewport& vp, Ellipse& e) {
  const glm::dvec3 c(d.centre), n = glm::normalize(glm::dvec3(d.normal));
  const glm::dvec3 a = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0))
                                                          : glm::cross(n, glm::dvec3(0, 1, 0)));
  const glm::dvec3 b = glm::cross(n, a);
  glm::dvec2 p[5];
  const glm::dvec3 at[5] = {c, c + a * double(d.radius), c - a * double(d.radius),
                            c + b * double(d.radius), c - b * double(d.radius)};
  double depth = 0;
  for (int k = 0; k < 5; ++k) {
    double z = 0;
    if (!project(camera, vp, at[k], p[k].x, p[k].y, z)) return false;
    if (k == 0) depth = z;
  }
  e.disk = &d;
  e.depth = depth;
  e.c = p[0];
  e.ja = 0.5 * (p[1] - p[2]);
  e.jb = 0.5 * (p[3] - p[4]);
  return true;
}

// The ellipse as four cubic Béziers: the affine image of the usual circle's.
void ellipse_path(cairo_t* cr, const Ellipse& e) {
  constexpr double k = 0.5522847498307936;
  auto to = [&](double u, double v) { return e.c + u * e.ja + v * e.jb; };
  auto curve = [&](glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    cairo_curve_to(cr, a.x, a.y, b.x, b.y, c.x, c.y);
  };
  const glm::dvec2 start = to(1, 0);
  cairo_move_to(cr, start.x, start.y);
  curve(to(1, k), to(k, 1), to(0, 1));
  curve(to(-k, 1), to(-1, k), to(-1, 0));
  curve(to(-1, -k), to(-k, -1), to(0, -1));
  curve(to(k, -1), to(1, -k), to(1, 0));
  cairo_close_path(cr);
}

struct Group {
  std::string name;  // "object / pass"
  std::string id;    // for SVG
  double alpha = 1;  // laid over with this opacity
  bool opaque_fill = false;
  bool pen = false;
  float pen_px = 0;
  std::vector<Ellipse> ellipses;
  // A polygon object's faces (triangles in pixels, back to front, each one colour) and its
  // silhouette pieces (segments in pixels, stroked pen_px wide with round ends).
  struct Face {
    glm::dvec2 p[3];
    glm::vec4 colour;
    double depth = 0;
  };
  std::vector<Face> faces;
  std::vector<std::array<glm::dvec2, 2>> segments;
  glm::vec4 segment_colour{0, 0, 0, 1};
  // Where a silhouette or halftone group's disks are hidden (shown_pixels()): the outlines of
  // those pixels (mask_outlines(), in the view's pixels), which the group is clipped out of.
  std::vector<std::vector<glm::dvec2>> clip;
  int clip_layer = -1;  // the layer whose disks these are, where they are clipped
  // A point layer's occluders and halftone: also clipped to where its surface faces the eye
  // (ViewDisks::clip, as glrender's stencil clips them), so that no disk reaches past the line.
  int surface_layer = -1;
  double hidden_within = 0;  // hidden(): an occluder's radius, the layer's
  int phase = 0;             // the groups are laid on the page by phase, then as made (see write())
  std::size_t items() const { return ellipses.size() + faces.size() + segments.size(); }
};

// A polygon layer's faces as they are drawn: those shown_faces() keeps, in pixels, each filled
// with the mean of its vertices' colours, back to front.
std::vector<Group::Face> visible_faces(const Polygons& g, const Mesh& mesh, const Camera& camera,
                                       const Viewport& view, const DiskRaster& raster,
                                       std::size_t& culled) {
  const std::vector<std::uint8_t> shown = exporters::shown_faces(mesh, camera, raster);
  std::vector<Group::Face> out;
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const auto& t = mesh.triangles[k];
    bool keep = shown[k];
    Group::Face f;
    for (int v = 0; v < 3 && keep; ++v) {
      double d = 0;
      keep = project(camera, view, glm::dvec3(mesh.vertices[t[v]]), f.p[v].x, f.p[v].y, d);
    }
    const glm::dvec3 mid = (glm::dvec3(mesh.vertices[t[0]]) + glm::dvec3(mesh.vertices[t[1]]) +
                            glm::dvec3(mesh.vertices[t[2]])) /
                           3.0;
    double x = 0, y = 0, z = 0;
    keep = keep && project(camera, raster.viewport, mid, x, y, z);
    if (!keep) {
      ++culled;
      continue;
    }
    f.colour = g.face_colour(k);
    f.depth = z;
    out.push_back(f);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Group::Face& a, const Group::Face& b) { return a.depth > b.depth; });
  return out;
}

// An ellipse's semi-axes and the direction of its major one, in pixels.
struct Axes {
  double major = 0, minor = 0;
  glm::dvec2 along{1, 0};
};
Axes axes_of(const Ellipse& e) {
  const double sxx = e.ja.x * e.ja.x + e.jb.x * e.jb.x, sxy = e.ja.x * e.ja.y + e.jb.x * e.jb.y,
               syy = e.ja.y * e.ja.y + e.jb.y * e.jb.y;
  const double mid = 0.5 * (sxx + syy),
               disc = std::sqrt(std::max(mid * mid - (sxx * syy - sxy * sxy), 0.0));
  const double l1 = mid + disc, l2 = std::max(mid - disc, 0.0);
  Axes a;
  a.major = std::sqrt(l1);
  a.minor = std::sqrt(l2);
  if (std::abs(sxy) > 1e-12 * std::max(l1, 1e-300))
    a.along = glm::normalize(glm::dvec2(l1 - syy, sxy));
  else
    a.along = sxx >= syy ? glm::dvec2(1, 0) : glm::dvec2(0, 1);
  return a;
}

// A silhouette line: the centres of the silhouette disks it passes, in order, thinned, and the
// width of the line they draw.
struct Line {
  std::vector<glm::dvec2> points;
  double width = 0;
  glm::vec4 colour{0, 0, 0, 1};
};

// How far, in pixels, a merged line may pass from the disk centres it leaves out.
constexpr double kLineTolerancePx = 0.25;

// Douglas and Peucker's simplification: the fewest of `p`'s points, its ends kept, such that
// every point left out lies within `tolerance` of the polyline through the rest.
std::vector<glm::dvec2> simplified(const std::vector<glm::dvec2>& p, double tolerance) {
  if (p.size() < 3) return p;
  std::vector<bool> keep(p.size(), false);
  keep.front() = keep.back() = true;
  std::vector<std::pair<std::size_t, std::size_t>> spans = {{0, p.size() - 1}};
  while (!spans.empty()) {
    const auto [a, b] = spans.back();
    spans.pop_back();
    const glm::dvec2 d = p[b] - p[a];
    const double l = glm::length(d);
    double worst = 0;
    std::size_t at = a;
    for (std::size_t k = a + 1; k < b; ++k) {
      const glm::dvec2 q = p[k] - p[a];
      const double off = l > 0 ? std::abs(d.x * q.y - d.y * q.x) / l : glm::length(q);
      if (off > worst) worst = off, at = k;
    }
    if (worst <= tolerance) continue;
    keep[at] = true;
    spans.push_back({a, at});
    spans.push_back({at, b});
  }
  std::vector<glm::dvec2> out;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (keep[k]) out.push_back(p[k]);
  return out;
}

// Chains an object's silhouette disks into lines: from each disk not yet taken, the nearest
// untaken disk within reach that lies ahead along the line (its centre within 60 degrees of the
// current direction, which starts along the disk's major axis), until none is; then the same
// backward. Points closer than a disk's semi-axis to the last one kept are dropped, then those
// within kLineTolerancePx of the line through the rest (simplified(); the curve through what is
// left is smoothed when drawn). Chains of one disk stay ellipses (`single`).
std::vector<Line> silhouette_lines(const std::vector<Ellipse>& es, float pen_px,
                                   std::vector<const Ellipse*>& single) {
  std::vector<Line> lines;
  if (es.empty()) return lines;
  std::vector<Axes> ax(es.size());
  std::vector<double> majors(es.size());
  for (std::size_t i = 0; i < es.size(); ++i) majors[i] = (ax[i] = axes_of(es[i])).major;
  std::vector<double> sorted = majors;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double step = std::max(sorted[sorted.size() / 2], 0.5);
  const double reach = 2.5 * step;
  // A grid of cells `reach` wide for the neighbour queries.
  std::map<std::pair<long, long>, std::vector<std::size_t>> grid;
  auto cell = [&](const glm::dvec2& p) {
    return std::pair<long, long>(long(std::floor(p.x / reach)), long(std::floor(p.y / reach)));
  };
  for (std::size_t i = 0; i < es.size(); ++i) grid[cell(es[i].c)].push_back(i);
  std::vector<bool> taken(es.size(), false);
  auto next = [&](std::size_t from, const glm::dvec2& dir) -> long {
    const auto [cx, cy] = cell(es[from].c);
    long best = -1;
    double best_d = reach * reach;
    for (long y = cy - 1; y <= cy + 1; ++y)
      for (long x = cx - 1; x <= cx + 1; ++x) {
        const auto it = grid.find({x, y});
        if (it == grid.end()) continue;
        for (const std::size_t j : it->second) {
          if (taken[j]) continue;
          const glm::dvec2 d = es[j].c - es[from].c;
          const double d2 = glm::dot(d, d);
          if (d2 >= best_d || d2 == 0) continue;
          if (glm::dot(d, dir) < 0.5 * std::sqrt(d2)) continue;
          best_d = d2;
          best = static_cast<long>(j);
        }
      }
    return best;
  };
  auto walk = [&](std::size_t start, glm::dvec2 dir) {
    std::vector<std::size_t> path;
    std::size_t cur = start;
    for (long j; (j = next(cur, dir)) >= 0;) {
      const auto k = static_cast<std::size_t>(j);
      taken[k] = true;
      const glm::dvec2 moved = glm::normalize(es[k].c - es[cur].c);
      dir = glm::dot(ax[k].along, moved) >= 0 ? ax[k].along : -ax[k].along;
      // Follow the turn of the line as well as the next disk's axis.
      dir = glm::normalize(dir + moved);
      path.push_back(k);
      cur = k;
    }
    return path;
  };
  for (std::size_t i = 0; i < es.size(); ++i) {
    if (taken[i]) continue;
    taken[i] = true;
    const std::vector<std::size_t> ahead = walk(i, ax[i].along), behind = walk(i, -ax[i].along);
    if (ahead.empty() && behind.empty()) {
      single.push_back(&es[i]);
      continue;
    }
    std::vector<std::size_t> chain(behind.rbegin(), behind.rend());
    chain.push_back(i);
    chain.insert(chain.end(), ahead.begin(), ahead.end());
    Line line;
    line.colour = es[i].disk->colour;
    std::vector<double> minors;
    for (const std::size_t k : chain) {
      minors.push_back(ax[k].minor);
      const bool last = k == chain.back();
      if (line.points.empty() || last ||
          glm::distance(line.points.back(), es[k].c) >= 0.75 * std::max(ax[k].major, 0.5))
        line.points.push_back(es[k].c);
    }
    std::nth_element(minors.begin(), minors.begin() + minors.size() / 2, minors.end());
    line.width = pen_px + 2 * minors[minors.size() / 2];
    line.points = simplified(line.points, kLineTolerancePx);
    // The end disks reach a semi-axis past their centres.
    auto extend = [&](glm::dvec2& end, const glm::dvec2& inner, std::size_t disk) {
      const glm::dvec2 d = end - inner;
      const double l = glm::length(d);
      if (l > 0) end += d / l * std::max(0.0, ax[disk].major - 0.5 * line.width);
    };
    if (line.points.size() >= 2) {
      extend(line.points.front(), line.points[1], chain.front());
      extend(line.points.back(), line.points[line.points.size() - 2], chain.back());
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

// A smooth curve through the points (Catmull-Rom, as cubic Béziers).
void line_path(cairo_t* cr, const std::vector<glm::dvec2>& p) {
  cairo_move_to(cr, p[0].x, p[0].y);
  if (p.size() == 2) return cairo_line_to(cr, p[1].x, p[1].y);
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const glm::dvec2 p0 = p[i ? i - 1 : 0], p1 = p[i], p2 = p[i + 1],
                     p3 = p[std::min(i + 2, p.size() - 1)];
    const glm::dvec2 c1 = p1 + (p2 - p0) / 6.0, c2 = p2 - (p3 - p1) / 6.0;
    cairo_curve_to(cr, c1.x, c1.y, c2.x, c2.y, p2.x, p2.y);
  }
}

// The raster a group's clip is found on: kClipScale of its pixels a view pixel a side (4 x 4,
// as many as glrender's print render has samples), at most kClipRaster on the long side.
constexpr int kClipScale = 4;
constexpr int kClipRaster = 5000;

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

const xmlChar* X(const char* s) { return reinterpret_cast<const xmlChar*>(s); }

// Cairo writes each group into <defs> and a <use> of it in the page (wrapped in a <g> holding
// its clip where it has one); the groups become the
// page's own named layers (Inkscape's layer label and group mode), in drawing order.
std::string named_svg(const std::string& svg, const std::vector<Group>& groups,
                      const std::string& title, const fs::path& path) {
  std::unique_ptr<xmlDoc, void (*)(xmlDocPtr)> doc(
      xmlReadMemory(svg.data(), static_cast<int>(svg.size()), "cairo.svg", "UTF-8",
                    XML_PARSE_NONET | XML_PARSE_HUGE | XML_PARSE_NOBLANKS),
      xmlFreeDoc);
  if (!doc) throw Error(FileLoc(path), "cairo wrote SVG that does not parse");
  xmlNodePtr root = xmlDocGetRootElement(doc.get());
  xmlNsPtr ink = xmlNewNs(root, X("http://www.inkscape.org/namespaces/inkscape"), X("inkscape"));
  std::map<std::string, xmlNodePtr> defined;
  xmlNodePtr page = nullptr;
  for (xmlNodePtr n = root->children; n; n = n->next) {
    if (n->type != XML_ELEMENT_NODE) continue;
    if (xmlStrEqual(n->name, X("defs"))) {
      for (xmlNodePtr g = n->children; g; g = g->next)
        if (g->type == XML_ELEMENT_NODE && xmlStrEqual(g->name, X("g")))
          if (xmlChar* id = xmlGetProp(g, X("id"))) {
            defined[reinterpret_cast<const char*>(id)] = g;
            xmlFree(id);
          }
    } else if (xmlStrEqual(n->name, X("g"))) {
      page = n;
    }
  }
  if (!page) throw Error(FileLoc(path), "cairo's SVG has no page group");
  std::size_t k = 0;
  // The group a <use> shows, named, in place of the <use> (before `at`); `clip` the <g> that
  // clips it, if any.
  auto take = [&](xmlNodePtr use, xmlNodePtr clip, xmlNodePtr at) {
    xmlChar* href = xmlGetProp(use, X("href"));
    const std::string ref = href ? reinterpret_cast<const char*>(href) : "";
    xmlFree(href);
    const auto found = ref.size() > 1 ? defined.find(ref.substr(1)) : defined.end();
    if (found == defined.end() || k >= groups.size())
      throw Error(FileLoc(path), "cairo's SVG does not hold the groups drawn");
    xmlNodePtr g = found->second;
    defined.erase(found);
    xmlUnlinkNode(g);
    xmlUnsetProp(g, X("clip-path"));  // the page's
    if (clip)
      for (const char* attribute : {"clip-path", "clip-rule"})
        if (xmlChar* value = xmlGetProp(clip, X(attribute))) {
          xmlSetProp(g, X(attribute), value);
          xmlFree(value);
        }
    xmlSetProp(g, X("id"), X(groups[k].id.c_str()));
    xmlSetNsProp(g, ink, X("label"), X(groups[k].name.c_str()));
    xmlSetNsProp(g, ink, X("groupmode"), X("layer"));
    if (groups[k].alpha < 1) {
      char op[32];
      std::snprintf(op, sizeof op, "%.4g", groups[k].alpha);
      xmlSetProp(g, X("opacity"), X(op));
    }
    xmlAddPrevSibling(at, g);
    ++k;
  };
  auto is = [](xmlNodePtr n, const char* name) {
    return n->type == XML_ELEMENT_NODE && xmlStrEqual(n->name, X(name));
  };
  for (xmlNodePtr n = page->children; n;) {
    xmlNodePtr next = n->next;
    if (is(n, "use")) {
      take(n, nullptr, n);
      xmlUnlinkNode(n);
      xmlFreeNode(n);
    } else if (is(n, "g") && n->children) {
      // Clipped groups' <use>s are wrapped in a <g> that holds the clip: one for each, or
      // one for several in a row when their clips are the same (cairo sets it once).
      bool uses = true;
      for (xmlNodePtr c = n->children; c; c = c->next) uses = uses && is(c, "use");
      if (uses) {
        for (xmlNodePtr c = n->children; c; c = c->next) take(c, n, n);
        xmlUnlinkNode(n);
        xmlFreeNode(n);
      }
    }
    n = next;
  }
  if (k != groups.size()) throw Error(FileLoc(path), "cairo's SVG does not hold the groups drawn");
  // The page group's content moves up to the root, so the layers are top-level as Inkscape
  // expects them.
  while (xmlNodePtr c = page->children) {
    xmlUnlinkNode(c);
    xmlAddPrevSibling(page, c);
  }
  xmlUnlinkNode(page);
  xmlFreeNode(page);
  if (!title.empty()) {
    xmlNodePtr t = xmlNewNode(nullptr, X("title"));
    // Text content, which libxml2 escapes; XML 1.0 has no control characters or bad UTF-8.
    xmlNodeAddContent(t, X(printable_utf8(title).c_str()));
    if (root->children)
      xmlAddPrevSibling(root->children, t);
    else
      xmlAddChild(root, t);
  }
  xmlChar* out = nullptr;
  int size = 0;
  xmlDocDumpFormatMemoryEnc(doc.get(), &out, &size, "UTF-8", 1);
  std::string text(reinterpret_cast<const char*>(out), static_cast<std::size_t>(size));
  xmlFree(out);
  return text;
}

}  // namespace

VectorSummary write(const Frame& f, const exporters::ExportOptions& o, const fs::path& path,
                    Format format) {
  const std::vector<ViewDisks>& layers = f.layers;
  const Camera& camera = f.camera;
  const int width = f.viewport.width, height = f.viewport.height;
  const std::vector<std::string> names = f.layer_names();
  if (width < 1 || height < 1)
    throw Error(FileLoc(path), "page size must be at least 1 x 1 pixels");
  if (!(o.dpi > 0)) throw Error(FileLoc(path), "dpi must be positive");
  exporters::require_made_disks(layers, FileLoc(path));
  AtomicFile out(path);
  const Viewport view{width, height};
  // Hidden is decided per disk on classify()'s raster (kVisibilityRaster a side at most): a finer
  // one only costs time at print sizes (4096 took 1.8 s for scenes/brain.toml on A4).
  const Viewport raster = visibility_viewport(view);
  // What hides: the occluder and halftone disks of the opaque objects.
  std::vector<const Disk*> hiding;
  std::vector<std::size_t> hiding_layer;  // the layer of each
  std::vector<bool> translucent(layers.size());
  for (std::size_t n = 0; n < layers.size(); ++n) {
    translucent[n] = fabrica::translucent(layers[n]);
    if (translucent[n]) continue;
    for (const auto* set : {&layers[n].occluders, &layers[n].halftone})
      for (const Disk& d : *set) hiding.push_back(&d), hiding_layer.push_back(n);
  }
  DiskRaster nearest = rasterise(hiding, camera, raster);
  std::unordered_set<const Disk*> owns;
  for (const std::int32_t i : nearest.index)
    if (i >= 0) owns.insert(hiding[static_cast<std::size_t>(i)]);
  // The opaque polygon objects' faces hide too: where one is nearer, the pixel is that layer's
  // (index -2 - layer).
  std::vector<Mesh> meshes(layers.size());
  std::vector<DiskRaster> mesh_rasters(layers.size());
  for (std::size_t n = 0; n < layers.size(); ++n) {
    if (layers[n].polygons.empty()) continue;
    meshes[n] = exporters::mesh_of(layers[n].polygons);
    mesh_rasters[n] = rasterise(meshes[n], camera, raster);
    if (translucent[n]) continue;
    for (std::size_t p = 0; p < nearest.depth.size(); ++p)
      if (mesh_rasters[n].depth[p] < nearest.depth[p])
        nearest.depth[p] = mesh_rasters[n].depth[p],
        nearest.index[p] = -2 - static_cast<std::int32_t>(n);
  }
  auto hidden = [&](const Disk& d, double tolerance) {
    if (owns.count(&d)) return false;
    double x = 0, y = 0, z = 0;
    if (!project(camera, raster, glm::dvec3(d.centre), x, y, z)) return true;
    const int i = int(std::floor(x)), j = int(std::floor(y));
    if (i < 0 || j < 0 || i >= raster.width || j >= raster.height) return false;  // off the raster
    return z > nearest.depth[std::size_t(j) * raster.width + i] + tolerance;
  };

  // Painter's order between objects: the opaque ones farthest first, by the median depth of
  // the pixels they show (an object drawn later must be the one in front where two overlap),
  // then the translucent ones in the layers' order.
  std::vector<std::vector<float>> shown(layers.size());
  for (std::size_t p = 0; p < nearest.index.size(); ++p)
    if (const std::int32_t i = nearest.index[p]; i >= 0)
      shown[hiding_layer[static_cast<std::size_t>(i)]].push_back(nearest.depth[p]);
    else if (i <= -2)
      shown[static_cast<std::size_t>(-2 - i)].push_back(nearest.depth[p]);
  std::vector<double> median(layers.size(), 0);
  for (std::size_t n = 0; n < layers.size(); ++n)
    if (!shown[n].empty()) {
      auto mid = shown[n].begin() + static_cast<std::ptrdiff_t>(shown[n].size() / 2);
      std::nth_element(shown[n].begin(), mid, shown[n].end());
      median[n] = *mid;
    }
  std::vector<std::size_t> order;
  for (std::size_t n = 0; n < layers.size(); ++n)
    if (!translucent[n]) order.push_back(n);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return median[a] > median[b]; });
  for (std::size_t n = 0; n < layers.size(); ++n)
    if (translucent[n]) order.push_back(n);

  VectorSummary summary;
  std::vector<Group> groups;
  for (const std::size_t n : order) {
    const ViewDisks& l = layers[n];
    const std::string name =
        n < names.size() && !names[n].empty() ? names[n] : "object " + std::to_string(n);
    const double r_occ = l.occluders.empty() ? 0.0 : double(l.occluders.front().radius);
    // An opaque point object's surface under its disks (ViewDisks::underlay): laid first, its
    // occluders over it.
    if (const Polygons& u = l.underlay; !u.empty() && !translucent[n]) {
      Group g;
      g.name = printable_utf8(name) + " / underlay";
      g.id = exporters::layer_stem(n, name) + "-underlay";
      const Mesh mesh = exporters::mesh_of(u);
      g.faces =
          visible_faces(u, mesh, camera, view, rasterise(mesh, camera, raster), summary.culled);
      summary.faces += g.faces.size();
      if (!g.faces.empty()) groups.push_back(std::move(g));
    }
    const std::vector<Disk>* sets[3] = {&l.occluders, &l.silhouettes, &l.halftone};
    for (int p = 0; p < 3; ++p) {
      Group g;
      g.name = printable_utf8(name) + " / " + exporters::kPassName[p];
      g.id = exporters::layer_stem(n, name) + "-" + exporters::kPassName[p];
      g.pen = p == 1;
      g.pen_px = l.silhouette_width;
      g.hidden_within = r_occ;
      g.phase = translucent[n] ? 3 : !l.polygons.empty() ? 0 : p == 0 ? 0 : p == 2 ? 1 : 2;
      if (p == 0 && translucent[n] && !l.occluders.empty()) {
        g.alpha = l.occluders.front().colour.a;
        g.opaque_fill = true;
      }
      if (const Polygons& poly = l.polygons; !poly.empty() && p < 2) {
        if (p == 0) {
          g.name = printable_utf8(name) + " / faces";
          g.id = exporters::layer_stem(n, name) + "-faces";
          g.faces = visible_faces(poly, meshes[n], camera, view, mesh_rasters[n], summary.culled);
          if (translucent[n]) g.alpha = poly.scale.front().a, g.opaque_fill = true;
        } else {
          g.segment_colour = poly.silhouette_colour;
          for (const Segment& e : poly.visible_edges) {
            std::array<glm::dvec2, 2> s2;
            double za = 0, zb = 0;
            if (!project(camera, view, glm::dvec3(e.a), s2[0].x, s2[0].y, za) ||
                !project(camera, view, glm::dvec3(e.b), s2[1].x, s2[1].y, zb))
              continue;
            // Another object in front covers it: the objects are painted back to front.
            g.segments.push_back(s2);
          }
        }
        if (g.items() == 0) continue;
        summary.faces += g.faces.size();
        summary.segments += g.segments.size();
        groups.push_back(std::move(g));
        continue;
      }
      const std::vector<Disk>& set = *sets[p];
      for (std::size_t k = 0; k < set.size(); ++k) {
        const Disk& d = set[k];
        if (p == 1 && !exporters::exported_silhouette(l, k, translucent[n])) {
          ++summary.culled;
          continue;
        }
        // A group clipped where it is hidden leaves out the disks hidden at every pixel they
        // cover (found with the clip); the others, those hidden by the nearest surface there.
        const bool clip_later = p > 0 && !(p == 1 && o.merge_silhouettes);
        Ellipse e;
        if ((!clip_later && hidden(d, 2.0 * std::max(r_occ, double(d.radius)))) ||
            !project_ellipse(d, camera, view, e)) {
          ++summary.culled;
          continue;
        }
        g.ellipses.push_back(e);
      }
      if (g.ellipses.empty()) continue;
      std::stable_sort(g.ellipses.begin(), g.ellipses.end(),
                       [](const Ellipse& a, const Ellipse& b) { return a.depth > b.depth; });
      if (p > 0) g.clip_layer = static_cast<int>(n);
      if (p != 1 && l.clip) g.surface_layer = static_cast<int>(n);
      summary.ellipses += g.ellipses.size();
      groups.push_back(std::move(g));
    }
  }
  // Each silhouette and halftone group of disks clipped to what of them a depth buffer
  // shows: in front of the opaque objects' occluders and faces (and a translucent object's own
  // occluders or faces), as glrender tests them; drawn whole, the occluders nearer than a
  // disk's centre would not cut it. A polygon object's halftone disks too.
  const double clip_scale =
      std::min(double(kClipScale), double(kClipRaster) / std::max(view.width, view.height));
  const Viewport clip_raster = {std::max(1, int(std::lround(view.width * clip_scale))),
                                std::max(1, int(std::lround(view.height * clip_scale)))};
  const double to_view = double(view.width) / clip_raster.width,
               to_view_y = double(view.height) / clip_raster.height;
  // Merged silhouette lines stay unclipped: they are for editing, and the clip would weigh
  // four times the lines (283 kB against 69 kB for scenes/brain.toml at 1200 x 900).
  std::vector<std::size_t> clipped;
  for (std::size_t k = 0; k < groups.size(); ++k)
    if (groups[k].clip_layer >= 0 && !(groups[k].pen && o.merge_silhouettes)) clipped.push_back(k);
  std::vector<float> front;
  std::map<std::size_t, std::vector<float>> own_front;  // a translucent layer's, with its own
  if (!clipped.empty()) {
    auto occluders_of = [&](auto&& take) {
      std::vector<const Disk*> out;
      for (std::size_t n = 0; n < layers.size(); ++n)
        if (take(n))
          for (const Disk& d : layers[n].occluders) out.push_back(&d);
      return out;
    };
    // A polygon layer's face depth on the clip raster: the culling raster's where the two are
    // one (views up to kVisibilityRaster a side), rasterised again where not.
    auto face_depth = [&](std::size_t n) {
      const DiskRaster& done = mesh_rasters[n];
      if (done.viewport.width == clip_raster.width && done.viewport.height == clip_raster.height)
        return done.depth;
      return rasterise(meshes[n], camera, clip_raster).depth;
    };
    front = nearest_depth(occluders_of([&](std::size_t n) { return !translucent[n]; }), camera,
                          clip_raster);
    for (std::size_t n = 0; n < layers.size(); ++n)
      if (!translucent[n] && !layers[n].polygons.empty()) {
        const std::vector<float> faces = face_depth(n);
        for (std::size_t p = 0; p < front.size(); ++p) front[p] = std::min(front[p], faces[p]);
      }
    for (const std::size_t k : clipped)
      if (const auto n = static_cast<std::size_t>(groups[k].clip_layer);
          translucent[n] && !own_front.count(n)) {
        // glrender writes a translucent layer's own depth first: its occluders', or its faces'.
        std::vector<float> own =
            layers[n].polygons.empty()
                ? nearest_depth(occluders_of([&](std::size_t m) { return m == n; }), camera,
                                clip_raster)
                : face_depth(n);
        for (std::size_t p = 0; p < own.size(); ++p) own[p] = std::min(own[p], front[p]);
        own_front[n] = std::move(own);
      }
  }
  // Each clipped surface's outside on the clip's raster: 1 where its facing part is not. The
  // surfaces one a core.
  std::map<std::size_t, std::vector<std::uint8_t>> outside;
  for (const Group& g : groups)
    if (g.surface_layer >= 0) outside[std::size_t(g.surface_layer)];
  std::vector<std::pair<const std::size_t, std::vector<std::uint8_t>>*> surfaces;
  for (auto& entry : outside) surfaces.push_back(&entry);
  detail::parallel_pieces(surfaces.size(), 0, [&](std::size_t k, int) {
    std::vector<std::uint8_t>& out = surfaces[k]->second;
    out = coverage(facing_part(*layers[surfaces[k]->first].clip, camera).mesh, camera, clip_raster);
    for (auto& v : out) v = !v;
  });
  std::vector<std::uint8_t> all_hidden(groups.size(), 0);
  std::vector<std::size_t> left_out(groups.size(), 0);  // disks hidden wherever they cover
  detail::parallel_pieces(clipped.size(), 0, [&](std::size_t q, int) {
    Group& g = groups[clipped[q]];
    const auto n = static_cast<std::size_t>(g.clip_layer);
    std::vector<const Disk*> disks;
    for (const Ellipse& e : g.ellipses) disks.push_back(e.disk);
    // The disks hidden at every pixel they cover are left out, and the pixels found again
    // without them: those they alone cover need no clip.
    const std::vector<float>& in_front = translucent[n] ? own_front.at(n) : front;
    const double pen = g.pen ? g.pen_px / to_view : 0.0;
    std::vector<std::uint8_t> shows;
    std::vector<std::uint8_t> shown =
        shown_pixels(disks, camera, clip_raster, in_front, pen, &shows);
    // A disk that covers no pixel centre there (a dot smaller than a pixel, one seen edge on)
    // is hidden where its centre is, as the occluders are.
    std::size_t kept = 0;
    for (std::size_t k = 0; k < g.ellipses.size(); ++k)
      if (shows[k] == 2 ||
          (shows[k] == 0 &&
           !hidden(*disks[k], 2.0 * std::max(g.hidden_within, double(disks[k]->radius)))))
        g.ellipses[kept] = g.ellipses[k], disks[kept++] = disks[k];
    left_out[clipped[q]] = g.ellipses.size() - kept;
    if (kept < g.ellipses.size() && kept > 0) {
      disks.resize(kept);
      shown = shown_pixels(disks, camera, clip_raster, in_front, pen);
    }
    g.ellipses.resize(kept);
    if (g.surface_layer >= 0) {  // hidden, too, outside the surface's facing part
      const std::vector<std::uint8_t>& out = outside.at(std::size_t(g.surface_layer));
      for (std::size_t p = 0; p < shown.size(); ++p)
        if (out[p] && shown[p] == 2) shown[p] = 1;
    }
    // Covered somewhere and shown nowhere: all of it hidden. (Covered nowhere: a disk whose
    // bounding square reaches behind a perspective eye, drawn as it is.)
    const bool covered = std::find(shown.begin(), shown.end(), 1) != shown.end();
    if (covered && std::find(shown.begin(), shown.end(), 2) == shown.end())
      all_hidden[clipped[q]] = 1;
    else
      g.clip = mask_outlines(shown, 1, clip_raster, to_view, to_view_y);
  });
  // An occluder group clipped to its surface alone: the page less the surface's outside, within
  // the box of the group's ellipses (outside it there is nothing to clip; the outlines of a
  // box, not of the page).
  for (Group& g : groups) {
    if (g.surface_layer < 0 || g.clip_layer >= 0 || g.ellipses.empty()) continue;
    glm::dvec2 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const Ellipse& e : g.ellipses) {
      const glm::dvec2 r = glm::abs(e.ja) + glm::abs(e.jb);
      lo = glm::min(lo, e.c - r), hi = glm::max(hi, e.c + r);
    }
    // In the clip raster's pixels, a pixel to spare each side.
    const int x0 = std::clamp(int(std::floor(lo.x / to_view)) - 1, 0, clip_raster.width);
    const int y0 = std::clamp(int(std::floor(lo.y / to_view_y)) - 1, 0, clip_raster.height);
    const int x1 = std::clamp(int(std::ceil(hi.x / to_view)) + 1, x0, clip_raster.width);
    const int y1 = std::clamp(int(std::ceil(hi.y / to_view_y)) + 1, y0, clip_raster.height);
    const Viewport box{x1 - x0, y1 - y0};
    if (box.width == 0 || box.height == 0) continue;
    const std::vector<std::uint8_t>& out = outside.at(std::size_t(g.surface_layer));
    std::vector<std::uint8_t> part(std::size_t(box.width) * box.height);
    for (int y = 0; y < box.height; ++y)
      std::copy_n(out.begin() + std::ptrdiff_t(std::size_t(y0 + y) * clip_raster.width + x0),
                  box.width, part.begin() + std::ptrdiff_t(std::size_t(y) * box.width));
    g.clip = mask_outlines(part, 1, box, to_view, to_view_y);
    for (auto& loop : g.clip)
      for (auto& q : loop) q += glm::dvec2(x0 * to_view, y0 * to_view_y);
  }
  std::vector<Group> kept;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    summary.culled += left_out[k];
    summary.ellipses -= left_out[k];
    if (all_hidden[k]) {
      summary.culled += groups[k].ellipses.size();
      summary.ellipses -= groups[k].ellipses.size();
      continue;
    }
    kept.push_back(std::move(groups[k]));
  }
  groups = std::move(kept);
  // Laid on the page pass by pass, as glrender's one depth buffer orders them: every opaque
  // object's occluders (a polygon object's faces, lines and halftone) first, the farthest
  // object first; then the point objects' halftone, then their silhouettes, each clipped where
  // it is hidden; the translucent objects last, each whole. Object by object, an object laid
  // later would paint its occluders over the lines of one in front of it where they overlap.
  // The pens last: in glrender they write the rim's depth, which hides a farther object's
  // halftone dots under a nearer one's outline (a dot in front of a pen is on a surface whose
  // occluders clip the pen there).
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& a, const Group& b) { return a.phase < b.phase; });
  summary.groups = groups.size();

  // Points: the page is the view at `dpi`; drawing is in the view's pixels.
  const double scale = 72.0 / o.dpi;
  summary.width_pt = width * scale;
  summary.height_pt = height * scale;
  std::string bytes;
  cairo_surface_t* surface =
      format == Format::svg
          ? cairo_svg_surface_create_for_stream(append, &bytes, summary.width_pt, summary.height_pt)
          : cairo_pdf_surface_create_for_stream(append, &bytes, summary.width_pt,
                                                summary.height_pt);
  if (format == Format::svg) {
    cairo_svg_surface_restrict_to_version(surface, CAIRO_SVG_VERSION_1_1);
    cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PT);
  } else {
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_TITLE,
                                   printable_utf8(o.title).c_str());
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "Fabrica");
  }
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, scale, scale);
  if (f.background.a > 0) {
    cairo_set_source_rgba(cr, f.background.r, f.background.g, f.background.b, f.background.a);
    cairo_rectangle(cr, 0, 0, width, height);
    cairo_fill(cr);
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const Group& g : groups) {
    cairo_push_group(cr);
    std::vector<const Ellipse*> ellipses;
    if (g.pen && o.merge_silhouettes) {
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
      // Each run of lines of one colour and width is one stroked path of many pieces: one
      // element in the file rather than one a line (whose style took half the bytes), and
      // where two lines cross, their union is drawn once.
      const std::vector<Line> lines = silhouette_lines(g.ellipses, g.pen_px, ellipses);
      for (std::size_t k = 0; k < lines.size();) {
        const Line& first = lines[k];
        cairo_set_source_rgba(cr, first.colour.r, first.colour.g, first.colour.b, first.colour.a);
        cairo_set_line_width(cr, first.width);
        for (; k < lines.size() && lines[k].colour == first.colour && lines[k].width == first.width;
             ++k) {
          line_path(cr, lines[k].points);
          ++summary.lines;
        }
        cairo_stroke(cr);
      }
    } else {
      for (const Ellipse& e : g.ellipses) ellipses.push_back(&e);
    }
    // Faces: filled, and stroked a pixel wide in their own colour so that neighbours meet
    // without the hairline gaps of two anti-aliased edges. Each run of faces of one colour (in
    // the back-to-front order) is one path, every triangle wound one way so that the non-zero
    // rule fills their union: one shape a run, not two a face (a flat-shaded object's faces are
    // one run).
    cairo_set_line_width(cr, 1.0);
    cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
    for (std::size_t k = 0; k < g.faces.size();) {
      const glm::vec4 c = g.faces[k].colour;
      cairo_set_source_rgba(cr, c.r, c.g, c.b, g.opaque_fill ? 1.0 : c.a);
      for (; k < g.faces.size() && g.faces[k].colour == c; ++k) {
        const Group::Face& f = g.faces[k];
        const glm::dvec2 a = f.p[1] - f.p[0], b = f.p[2] - f.p[0];
        const int second = a.x * b.y - a.y * b.x < 0 ? 2 : 1;
        cairo_move_to(cr, f.p[0].x, f.p[0].y);
        cairo_line_to(cr, f.p[second].x, f.p[second].y);
        cairo_line_to(cr, f.p[3 - second].x, f.p[3 - second].y);
        cairo_close_path(cr);
      }
      cairo_fill_preserve(cr);
      cairo_stroke(cr);
    }
    if (!g.segments.empty()) {
      const glm::vec4 c = g.segment_colour;
      cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a);
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
      cairo_set_line_width(cr, g.pen_px);
      for (const auto& e : g.segments) {
        cairo_move_to(cr, e[0].x, e[0].y);
        cairo_line_to(cr, e[1].x, e[1].y);
      }
      cairo_stroke(cr);
    }
    cairo_set_line_width(cr, g.pen_px);
    for (const Ellipse* ep : ellipses) {
      const Ellipse& e = *ep;
      const glm::vec4 c = e.disk->colour;
      cairo_set_source_rgba(cr, c.r, c.g, c.b, g.opaque_fill ? 1.0 : c.a);
      ellipse_path(cr, e);
      if (g.pen && g.pen_px > 0)
        cairo_fill_preserve(cr), cairo_stroke(cr);
      else
        cairo_fill(cr);
    }
    cairo_pop_group_to_source(cr);
    // Laid over whole, less the pixels where it is hidden (one clip for the group: cairo writes
    // a clip of its own for every shape drawn under one).
    cairo_save(cr);
    if (!g.clip.empty()) {
      cairo_rectangle(cr, 0, 0, width, height);
      // Each outline the other way round from the page's rectangle (the hidden pixels were on
      // its right), so that the non-zero rule gives what the even-odd one does: cairo's SVG
      // puts the rule on the clipped group, where SVG readers do not take it for the clip.
      for (const auto& loop : g.clip) {
        cairo_move_to(cr, loop.back().x, loop.back().y);
        for (std::size_t k = loop.size() - 1; k-- > 0;) cairo_line_to(cr, loop[k].x, loop[k].y);
        cairo_close_path(cr);
      }
      cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
      cairo_clip(cr);
    }
    if (g.alpha < 1)
      cairo_paint_with_alpha(cr, g.alpha);
    else
      cairo_paint(cr);
    cairo_restore(cr);
  }
  const cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t finished = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS || finished != CAIRO_STATUS_SUCCESS)
    throw Error(FileLoc(path),
                std::string("cairo: ") +
                    cairo_status_to_string(status != CAIRO_STATUS_SUCCESS ? status : finished));
  if (format == Format::svg) bytes = named_svg(bytes, groups, o.title, path);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
  summary.bytes = bytes.size();
  return summary;
}

}  // namespace fabrica::vector
