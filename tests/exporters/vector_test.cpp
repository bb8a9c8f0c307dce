// The SVG and PDF exporter against glrender, rasterised by independent tools (librsvg's
// rsvg-convert, poppler's pdftoppm): the same view must give the same picture (ink and object
// masks); the SVG must be well-formed (xmllint) with its named groups, the PDF valid (pdfinfo)
// at the page size asked for; names from a scene must stay text. FABRICA_TEST_IMAGES=DIR keeps
// the pictures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "../cli/nifti_writer.h"
#include "../extract/phantoms.h"
#include "../illustrate/sphere_points.h"
#include "compare.h"
#include "fabrica/exporters/blender.h"
#include "fabrica/exporters/pov.h"
#include "fabrica/exporters/process.h"
#include "fabrica/exporters/vector.h"
#include "fabrica/extract/smooth_surface.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/polygons.h"
#include "fabrica/illustrate/scene.h"
#include "images.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;
using test::expect_drawn;
using test::extract;
using test::orthographic_along_y;

fs::path temp(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_vector_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string tool(const std::string& name) {
  const auto p = find_program(name);
  return p ? p->string() : name;
}

void keep(const fs::path& file, const std::string& as) {
  if (const char* dir = std::getenv("FABRICA_TEST_IMAGES"))
    fs::copy_file(file, fs::path(dir) / as, fs::copy_options::overwrite_existing);
}

// The file rasterised at w x h pixels by an independent reader: drawn at kReadScale times the
// size and averaged down, kReadScale^2 samples a pixel as glrender's print render has. Drawn
// at w x h, a reader conflates coverages within a pixel (a clip that keeps half of a pixel
// that a disk half covers leaves it a quarter inked, where the disk's half there may be all of
// what is kept), and poppler's anti-aliasing moves edges about a quarter pixel up and left
// (the ink's centroid on the sphere: -0.23 px in x and y; rsvg-convert's is within 0.03).
constexpr int kReadScale = 4;
test::Rgba rasterise(const fs::path& file, int w, int h, double dpi) {
  const fs::path png = file.string() + ".png";
  test::ProcessResult r;
  if (file.extension() == ".svg") {
    r = test::run({tool("rsvg-convert"), "--width", std::to_string(kReadScale * w), "--height",
                   std::to_string(kReadScale * h), "--output", png.string(), file.string()});
  } else {
    r = test::run({tool("pdftoppm"), "-png", "-singlefile", "-r", std::to_string(kReadScale * dpi),
                   file.string(), file.string()});  // writes FILE.png
  }
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  return test::averaged(test::read_png(png), kReadScale);
}

// A field of pdfinfo's report ("Pages:           1"), trimmed.
std::string field(const std::string& report, const std::string& name) {
  std::istringstream in(report);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(name + ":", 0) == 0) {
      const auto v = l.find_first_not_of(' ', name.size() + 1);
      return v == std::string::npos ? "" : l.substr(v);
    }
  return "(no " + name + ")";
}

struct Result {
  test::Rgba gl, svg, pdf;
  vector::VectorSummary summary;
};

// glrender's picture and the SVG and PDF of the same layers and camera, all at w x h.
Result draw_all(const std::vector<ViewDisks>& layers, const Camera& camera, int w, int h,
                const std::string& name) {
  const fs::path dir = temp(name);
  gl::write_png(gl::render_image(layers, camera, glm::vec4(1), w, h, {}, gl::kTileSize, false,
                                 gl::kPrintSupersample),
                dir / "gl.png");
  exporters::ExportOptions o;
  o.dpi = 96;
  const Frame f = make_frame(layers, camera, {w, h}, {"object"});
  Result r;
  r.summary = vector::write(f, o, dir / "v.svg", vector::Format::svg);
  vector::write(f, o, dir / "v.pdf", vector::Format::pdf);
  r.gl = test::read_png(dir / "gl.png");
  r.svg = rasterise(dir / "v.svg", w, h, o.dpi);
  r.pdf = rasterise(dir / "v.pdf", w, h, o.dpi);
  EXPECT_EQ(r.svg.width, w);
  EXPECT_EQ(r.pdf.width, w);
  EXPECT_EQ(r.pdf.height, h);
  keep(dir / "gl.png", name + "_gl.png");
  keep(dir / "v.svg.png", name + "_svg.png");
  keep(dir / "v.pdf.png", name + "_pdf.png");
  keep(dir / "v.svg", name + ".svg");
  keep(dir / "v.pdf", name + ".pdf");
  fs::remove_all(dir);
  return r;
}

const glm::vec3 kWhite(1);

// Issue 8 asks for an ink IoU of at least 0.95 against glrender's print render (2 x 2
// supersampled, 16 samples a pixel). The silhouette and halftone groups are clipped out of where
// glrender's depth test hides them (shown_pixels(), on a raster of 4 x 4 of its pixels a view
// pixel), so the front occluders cut the inner half of each silhouette line and the edges of
// halftone dots under tilted neighbours, as there. The figures reached are in
// docs/export-vector.md (the brain scene's PDF 0.004 above the bound); the clip's groups are
// checked for in BrainSceneThroughTheCommandLine.
constexpr double kInkIou = 0.95;

TEST(VectorExport, SphereMatchesGlrender) {
  const test::PhantomView v = test::sphere_view(800, 600);
  const Result p = draw_all(v.layers, v.camera, v.width, v.height, "sphere");
  EXPECT_GT(p.summary.culled, 0u);  // the far side is left out
  const auto a = test::masks(p.gl, v.palette);
  for (const test::Rgba* im : {&p.svg, &p.pdf}) {
    const auto b = test::masks(*im, v.palette);
    expect_drawn(a, b);
    const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
    RecordProperty(im == &p.svg ? "svg_ink_iou" : "pdf_ink_iou", std::to_string(ink));
    RecordProperty(im == &p.svg ? "svg_object_iou" : "pdf_object_iou", std::to_string(object));
    EXPECT_GE(ink, kInkIou);
    EXPECT_GE(object, 0.98);
    test::expect_flat_colours_agree(p.gl, *im);  // the scene's colours, exactly
  }
}

// A voxel cube seen across a corner, as points from its smooth surface: the occluder disks
// tangent to the surface at its rounded edges reach past the contour's line, and glrender
// clips them to where the surface faces the eye (ViewDisks::clip). So do the SVG and the PDF:
// no pixel of the object's colour more than a pixel outside the triangles' own coverage
// (illustrate's raster of the mesh); without the clip (the layer's `clip` left out) there are.
TEST(VectorExport, DisksStayInsideTheSurfacesOutline) {
  const test::CubeAcrossACorner cube = test::cube_across_a_corner();
  const Mesh mesh = smooth_surface(cube.mask, cube.grid);
  const PointSet points = surface_samples(mesh, cube.grid);
  const Camera& c = cube.camera;
  constexpr int kSize = 600;
  DiskParams d;
  d.object_colour = {0.9f, 0.1f, 0.1f, 1};
  d.halftone = false;
  std::vector<ViewDisks> layers;
  layers.push_back(classify(points, c, {kSize, kSize}, d));
  ASSERT_TRUE(layers[0].clip);
  const DiskRaster cover = rasterise(mesh, c, {kSize, kSize});
  auto outside = [&](const test::Rgba& im) {
    std::size_t n = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const std::uint8_t* q = im.at(x, y);
        if (q[0] < q[1] + 60) continue;  // white background, black ink: the object is red
        bool near = false;
        for (int j = std::max(0, y - 1); j <= std::min(kSize - 1, y + 1) && !near; ++j)
          for (int i = std::max(0, x - 1); i <= std::min(kSize - 1, x + 1) && !near; ++i)
            near = cover.index[std::size_t(j) * kSize + i] >= 0;
        n += !near;
      }
    return n;
  };
  const Result clipped = draw_all(layers, c, kSize, kSize, "cube_clipped");
  layers[0].clip = nullptr;
  const Result whole = draw_all(layers, c, kSize, kSize, "cube_whole");
  std::printf(
      "cube across a corner: object pixels beyond its outline: SVG %zu, PDF %zu clipped; "
      "%zu, %zu whole; glrender %zu\n",
      outside(clipped.svg), outside(clipped.pdf), outside(whole.svg), outside(whole.pdf),
      outside(clipped.gl));
  EXPECT_EQ(outside(clipped.svg), 0u);
  EXPECT_EQ(outside(clipped.pdf), 0u);
  EXPECT_GT(outside(whole.svg), 100u);
}

// A polygon object: its faces back to front, its silhouette pieces as strokes, the halftone
// disks at the midpoints; the far faces left out.
TEST(VectorExport, APolygonObjectMatchesGlrender) {
  const test::PhantomView v = test::polygon_view();
  const Result p = draw_all(v.layers, v.camera, v.width, v.height, "polygons");
  EXPECT_GT(p.summary.faces, 100u);
  EXPECT_GT(p.summary.segments, 10u);
  EXPECT_GE(p.summary.culled, v.layers[0].polygons.triangles.size() / 3);  // the back faces
  const auto a = test::masks(p.gl, v.palette);
  for (const test::Rgba* im : {&p.svg, &p.pdf}) {
    const auto b = test::masks(*im, v.palette);
    expect_drawn(a, b);
    const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
    RecordProperty(im == &p.svg ? "svg_ink_iou" : "pdf_ink_iou", std::to_string(ink));
    RecordProperty(im == &p.svg ? "svg_object_iou" : "pdf_object_iou", std::to_string(object));
    EXPECT_GE(ink, kInkIou);
    EXPECT_GE(object, 0.98);
    test::expect_flat_colours_agree(p.gl, *im);
  }
}

TEST(VectorExport, HalftonedEllipsoidMatchesGlrenderInPerspective) {
  const test::PhantomView v = test::ellipsoid_view();
  const Result p = draw_all(v.layers, v.camera, v.width, v.height, "ellipsoid");
  const std::vector<glm::vec3>& palette = v.palette;
  const auto a = test::masks(p.gl, palette);
  for (const test::Rgba* im : {&p.svg, &p.pdf}) {
    const auto b = test::masks(*im, palette);
    expect_drawn(a, b);
    const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
    RecordProperty(im == &p.svg ? "svg_ink_iou" : "pdf_ink_iou", std::to_string(ink));
    RecordProperty(im == &p.svg ? "svg_object_iou" : "pdf_object_iou", std::to_string(object));
    EXPECT_GE(ink, kInkIou);
    EXPECT_GE(object, 0.98);
  }
}

// The real AAL scene through the command line: the files are valid for independent readers,
// carry the page size and the named groups, and look like glrender's picture.
TEST(VectorExport, BrainSceneThroughTheCommandLine) {
  const fs::path dir = temp("brain"), scene = fs::path(FABRICA_SCENES) / "brain.toml";
  const int w = 1200, h = 900;  // at the scene's 300 dpi: 4 x 3 inches, 288 x 216 pt
  const std::vector<std::string> size = {"--width", std::to_string(w), "--height",
                                         std::to_string(h)};
  auto fabrica = [&](std::vector<std::string> args) {
    args.insert(args.begin(), FABRICA_BIN);
    args.insert(args.end(), size.begin(), size.end());
    const test::ProcessResult r = test::run(args, test::kGlChildEnv);
    EXPECT_EQ(r.code, 0) << r.err;
    return r;
  };
  fabrica({"render", scene.string(), "-q", "-o", (dir / "gl.png").string()});
  const test::ProcessResult svg =
      fabrica({"export", "svg", scene.string(), "-o", (dir / "brain.svg").string()});
  // Each of the four objects: its underlay (the surface under its disks), occluders,
  // silhouettes and halftone.
  EXPECT_NE(svg.out.find("in 16 groups"), std::string::npos) << svg.out;
  fabrica({"export", "pdf", scene.string(), "-q", "-o", (dir / "brain.pdf").string()});

  const test::ProcessResult lint =
      test::run({tool("xmllint"), "--noout", (dir / "brain.svg").string()});
  EXPECT_EQ(lint.code, 0) << lint.err;
  const test::ProcessResult info = test::run({tool("pdfinfo"), (dir / "brain.pdf").string()});
  EXPECT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(field(info.out, "Pages"), "1") << info.out;
  EXPECT_EQ(field(info.out, "Page size"), "288 x 216 pts") << info.out;
  EXPECT_EQ(field(info.out, "Creator"), "Fabrica") << info.out;
  std::stringstream text;
  text << std::ifstream(dir / "brain.svg").rdbuf();
  for (const auto& o : load_scene(scene).objects)
    for (const char* pass : {"underlay", "occluder", "silhouette", "halftone"}) {
      const std::string label = "inkscape:label=\"" + o.name + " / " + pass + "\"";
      EXPECT_NE(text.str().find(label), std::string::npos) << label;
    }
  EXPECT_NE(text.str().find("width=\"288pt\" height=\"216pt\""), std::string::npos);
  // The silhouette and halftone layers are clipped out of where they are hidden: each layer
  // element holds its clip, which is defined.
  for (const char* pass : {"-silhouette\"", "-halftone\""}) {
    std::size_t layers = 0;
    for (std::size_t at = 0; (at = text.str().find(pass, at)) != std::string::npos; ++at) {
      const std::size_t start = text.str().rfind("<g ", at);
      const std::string head = text.str().substr(start, text.str().find('>', at) - start);
      const std::size_t url = head.find("clip-path=\"url(#");
      ASSERT_NE(url, std::string::npos) << head;
      const std::string id = head.substr(url + 16, head.find(')', url) - url - 16);
      EXPECT_NE(text.str().find("<clipPath id=\"" + id + "\""), std::string::npos) << id;
      ++layers;
    }
    EXPECT_EQ(layers, load_scene(scene).objects.size()) << pass;
  }

  std::vector<glm::vec3> palette{kWhite};
  for (const auto& o : load_scene(scene).objects) palette.emplace_back(o.color);
  const test::Rgba gl = test::read_png(dir / "gl.png");
  const auto a = test::masks(gl, palette);
  for (const char* f : {"brain.svg", "brain.pdf"}) {
    const test::Rgba im = rasterise(dir / f, w, h, 300);
    keep(dir / (std::string(f) + ".png"), std::string(f) + ".png");
    ASSERT_EQ(im.width, w);
    ASSERT_EQ(im.height, h);
    const auto b = test::masks(im, palette);
    expect_drawn(a, b);
    const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
    RecordProperty(std::string(f) + "_ink_iou", std::to_string(ink));
    RecordProperty(std::string(f) + "_object_iou", std::to_string(object));
    EXPECT_GE(ink, kInkIou);
    EXPECT_GE(object, 0.98);
  }
  keep(dir / "gl.png", "brain_vector_gl.png");
  fs::remove_all(dir);
}

// The bytes of an SVG's silhouette layers, with the clip paths they are clipped by.
std::size_t silhouette_bytes(const std::string& svg) {
  std::size_t total = 0;
  for (std::size_t at = 0; (at = svg.find("-silhouette\"", at)) != std::string::npos;) {
    const std::size_t start = svg.rfind("<g ", at), end = svg.find("</g>", at);
    if (start == std::string::npos || end == std::string::npos) break;
    total += end - start;
    const std::string head = svg.substr(start, svg.find('>', start) - start);
    if (const std::size_t url = head.find("clip-path=\"url(#"); url != std::string::npos) {
      const std::size_t id = url + 16;
      const std::string name = head.substr(id, head.find(')', id) - id);
      const std::size_t clip = svg.find("<clipPath id=\"" + name + "\""),
                        clip_end = svg.find("</clipPath>", clip);
      EXPECT_NE(clip, std::string::npos) << name;
      if (clip != std::string::npos) total += clip_end - clip;
    }
    at = end;
  }
  return total;
}

// Each object's silhouette disks chained into stroked lines: a lighter file (the issue's goal:
// the silhouette layers at least 5x smaller) that still draws glrender's lines.
TEST(VectorExport, MergedSilhouettesAreLinesAndFarLighter) {
  const fs::path dir = temp("merged"), scene = fs::path(FABRICA_SCENES) / "brain.toml";
  const int w = 1200, h = 900;
  auto fabrica = [&](std::vector<std::string> args) {
    args.insert(args.begin(), FABRICA_BIN);
    args.insert(args.end(), {"--width", std::to_string(w), "--height", std::to_string(h)});
    const test::ProcessResult r = test::run(args, test::kGlChildEnv);
    EXPECT_EQ(r.code, 0) << r.err;
    return r;
  };
  fabrica({"render", scene.string(), "-q", "-o", (dir / "gl.png").string()});
  fabrica({"export", "svg", scene.string(), "-q", "-o", (dir / "plain.svg").string()});
  const test::ProcessResult merged =
      fabrica({"export", "svg", scene.string(), "-o", (dir / "merged.svg").string(),
               "--merge-silhouettes"});
  EXPECT_NE(merged.out.find("silhouettes as "), std::string::npos) << merged.out;
  EXPECT_EQ(test::run({tool("xmllint"), "--noout", (dir / "merged.svg").string()}).code, 0);
  std::stringstream plain_text, merged_text;
  plain_text << std::ifstream(dir / "plain.svg").rdbuf();
  merged_text << std::ifstream(dir / "merged.svg").rdbuf();
  const std::size_t plain = silhouette_bytes(plain_text.str()),
                    lines = silhouette_bytes(merged_text.str());
  ASSERT_GT(plain, 10000u);
  ASSERT_GT(lines, 0u);
  RecordProperty("silhouette_bytes_plain", std::to_string(plain));
  RecordProperty("silhouette_bytes_merged", std::to_string(lines));
  EXPECT_GE(double(plain) / double(lines), 5.0) << plain << " vs " << lines;

  std::vector<glm::vec3> palette{kWhite};
  for (const auto& o : load_scene(scene).objects) palette.emplace_back(o.color);
  const auto a = test::masks(test::read_png(dir / "gl.png"), palette);
  const test::Rgba plain_im = rasterise(dir / "plain.svg", w, h, 300),
                   merged_im = rasterise(dir / "merged.svg", w, h, 300);
  keep(dir / "merged.svg.png", "brain_merged.svg.png");
  const auto b = test::masks(plain_im, palette), m = test::masks(merged_im, palette);
  const double ink_plain = test::iou(a.ink, b.ink), ink_merged = test::iou(a.ink, m.ink);
  RecordProperty("ink_iou_plain", std::to_string(ink_plain));
  RecordProperty("ink_iou_merged", std::to_string(ink_merged));
  EXPECT_GE(test::iou(a.object, m.object), 0.98);
  // The lines are drawn whole, not clipped to what the disks show (a clip would weigh four
  // times the lines): their ink is that of the disks drawn whole less the corners the smoothed
  // line cuts from the voxel terraces' jagged contours (measured 0.837 against the print render,
  // with the halftone clipped; 0.689 with nothing clipped; the clipped disks 0.961). The bound
  // holds the figure reached.
  EXPECT_GE(ink_merged, 0.82);
  EXPECT_GT(ink_plain, ink_merged);
  fs::remove_all(dir);
}

// Layers whose disks were left unmade (DiskParams::make_disks false: glrender's alone) are refused
// by every exporter with one line, before anything is written.
TEST(VectorExport, EveryExporterRefusesUnmadeDisks) {
  const fs::path dir = temp("unmade");
  const PointSet s = test::fibonacci_sphere({0, 0, 0}, 10, 2000);
  DiskParams p;
  p.make_disks = false;
  const Camera c = orthographic_along_y(40);
  const std::vector<ViewDisks> layers = {classify(s, c, {64, 48}, p)};
  ASSERT_FALSE(layers[0].unmade.empty());
  const Frame f = make_frame(layers, c, {64, 48});
  auto refused = [&](auto&& write, const fs::path& out) {
    try {
      write();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("left unmade"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(out.filename().string()), std::string::npos) << e.what();
      EXPECT_FALSE(fs::exists(out)) << out;
      return true;
    }
    return false;
  };
  EXPECT_TRUE(
      refused([&] { vector::write(f, {}, dir / "u.svg", vector::Format::svg); }, dir / "u.svg"));
  EXPECT_TRUE(refused([&] { pov::write_scene(f, {}, dir / "pov"); }, dir / "pov"));
  EXPECT_TRUE(refused([&] { blender::write_bundle(f, {}, dir / "bundle"); }, dir / "bundle"));
  fs::remove_all(dir);
}

// Names from a scene are text in the SVG and PDF: markup, entities and CDATA ends are escaped
// by libxml2 and cairo, never markup of their own.
TEST(VectorExport, HostileNamesStayText) {
  const fs::path dir = temp("evil");
  const std::string evil = "x\"/><script>alert(1)</script><g a=\"]]>&amp;<!--";
  const ViewDisks l = test::two_disks();
  exporters::ExportOptions po;
  po.title = evil;
  const Frame f = make_frame({l}, orthographic_along_y(40), {64, 48}, {evil});
  vector::write(f, po, dir / "e.svg", vector::Format::svg);
  vector::write(f, po, dir / "e.pdf", vector::Format::pdf);
  const test::ProcessResult lint =
      test::run({tool("xmllint"), "--noout", (dir / "e.svg").string()});
  EXPECT_EQ(lint.code, 0) << lint.err;
  const test::ProcessResult scripts = test::run(
      {tool("xmllint"), "--xpath", "count(//*[local-name()='script'])", (dir / "e.svg").string()});
  EXPECT_EQ(scripts.out, "0\n") << scripts.out << scripts.err;
  const test::ProcessResult label = test::run(
      {tool("xmllint"), "--xpath", "string(//*[local-name()='g']/@*[local-name()='label'])",
       (dir / "e.svg").string()});
  EXPECT_EQ(label.out, evil + " / occluder\n");
  const test::ProcessResult info = test::run({tool("pdfinfo"), (dir / "e.pdf").string()});
  EXPECT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(field(info.out, "Title"), evil) << info.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fabrica
