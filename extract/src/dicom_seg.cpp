// DICOM SEG through DCMTK's dcmseg (Debian's libdcmtk-dev): the segments, their frames and the
// multi-frame functional groups that place them (PS3.3 A.51: Pixel Measures and Plane Orientation
// (Patient), shared or per frame; Plane Position (Patient) and Segment Identification per frame).
// The only file that sees DCMTK's headers.
#include "dicom_seg.h"

#include <dcmtk/config/osconfig.h>  // first, as DCMTK asks
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmfg/fginterface.h>
#include <dcmtk/dcmfg/fgpixmsr.h>
#include <dcmtk/dcmfg/fgplanor.h>
#include <dcmtk/dcmfg/fgplanpo.h>
#include <dcmtk/dcmfg/fgseg.h>
#include <dcmtk/dcmiod/cielabutil.h>
#include <dcmtk/dcmseg/segdoc.h>
#include <dcmtk/dcmseg/segment.h>
#include <dcmtk/oflog/oflog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "fabrica/extract/label_table.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/memory.h"
#include "voxel_values.h"

namespace fabrica::detail {
namespace fs = std::filesystem;
namespace {

// DCMTK logs its warnings to standard error; Fabrica says what matters in its own errors.
void quiet_dcmtk() {
  static std::once_flag once;
  std::call_once(once, [] { OFLog::configure(OFLogger::OFF_LOG_LEVEL); });
}

// A DICOM Part 10 file ("DICM" after the 128-byte preamble) whose meta header names the
// Segmentation SOP class. Reads the meta header only.
bool is_seg_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  {
    std::ifstream in(path, std::ios::binary);
    char head[132];
    if (!in.read(head, sizeof head) || std::memcmp(head + 128, "DICM", 4) != 0) return false;
  }
  quiet_dcmtk();
  DcmFileFormat file;
  if (file.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength, ERM_metaOnly).bad())
    return false;
  OFString uid;
  return file.getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPClassUID, uid).good() &&
         uid == UID_SegmentationStorage;
}

std::string text(const OFCondition& c) { return c.text() ? c.text() : "unknown error"; }

// Millimetres as a reader writes them: 1.5, not 1.499999.
std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

struct SegCloser {
  void operator()(DcmSegmentation* s) const { delete s; }
};

struct Seg {
  Grid grid;
  std::size_t frames = 0, segments = 0;
  Uint16 most = 0;  // a fractional SEG's Maximum Fractional Value
  // The frames' pixels, uncompressed, as the file holds them (in `file`): bits packed across
  // frames for a binary SEG, a byte a pixel for a fractional one.
  const Uint8* pixels = nullptr;
  std::size_t pixel_bytes = 0;
  // Per frame: its slice (k) and its segment number.
  std::vector<std::int64_t> slice;
  std::vector<Uint16> segment;
  std::unique_ptr<DcmFileFormat> file;
  std::unique_ptr<DcmSegmentation, SegCloser> doc;  // declared after `file`: destroyed first
  LabelTable table;
};

glm::dvec3 lps_to_ras(glm::dvec3 v) { return {-v.x, -v.y, v.z}; }

template <class FG>
FG* group(FGInterface& fgs, std::size_t frame, DcmFGTypes::E_FGType type) {
  return dynamic_cast<FG*>(fgs.get(static_cast<Uint32>(frame), type));
}

Seg open_seg(const fs::path& path) {
  check_input_file(path);
  quiet_dcmtk();
  Seg s;
  // Kept while the segmentation lives: it is read from this dataset.
  s.file = std::make_unique<DcmFileFormat>();
  OFCondition loaded = s.file->loadFile(path.c_str());
  if (loaded.bad()) throw Error(FileLoc(path), "not a DICOM file DCMTK can read: " + text(loaded));
  DcmDataset& dataset = *s.file->getDataset();
  if (dataset.findAndGetUint16(DCM_MaximumFractionalValue, s.most).bad()) s.most = 0;
  Uint16 rows = 0, cols = 0;
  if (dataset.findAndGetUint16(DCM_Rows, rows).bad()) rows = 0;
  if (dataset.findAndGetUint16(DCM_Columns, cols).bad()) cols = 0;
  // The frames' size against the machine and against the pixel data there is, before DCMTK
  // decodes or dcmseg allocates them.
  Sint32 frames = 0;
  if (dataset.findAndGetSint32(DCM_NumberOfFrames, frames).bad() || frames < 0) frames = 0;
  {
    OFString type;
    dataset.findAndGetOFString(DCM_SegmentationType, type);
    const long double voxels = static_cast<long double>(rows) * cols * frames;
    if (voxels > static_cast<long double>(max_voxels()))
      throw Error(FileLoc(path), "a SEG of " + std::to_string(frames) + " frames of " +
                                     std::to_string(cols) + " x " + std::to_string(rows) +
                                     " pixels, more than this machine's memory allows");
    // Compressed pixel data (RLE, as some writers send it) decoded in place; what DCMTK has no
    // decoder for is refused.
    static std::once_flag rle;
    std::call_once(rle, [] { DcmRLEDecoderRegistration::registerCodecs(); });
    if (dataset.chooseRepresentation(EXS_LittleEndianExplicit, nullptr).bad())
      throw Error(FileLoc(path), "pixel data compressed in a way DCMTK cannot decode here");
    DcmElement* pixels = nullptr;
    Uint8* bytes = nullptr;
    if (dataset.findAndGetElement(DCM_PixelData, pixels).bad() || !pixels ||
        pixels->getUint8Array(bytes).bad() || !bytes)
      throw Error(FileLoc(path), "a SEG with no Pixel Data");
    s.pixels = bytes;
    s.pixel_bytes = pixels->getLength();
    const long double bits = voxels * (type == "FRACTIONAL" ? 8 : 1);
    if (bits > 8.0L * s.pixel_bytes)
      throw Error(FileLoc(path), std::to_string(frames) + " frames of " + std::to_string(cols) +
                                     " x " + std::to_string(rows) + " pixels, more than its " +
                                     std::to_string(s.pixel_bytes) + " bytes of pixel data");
  }
  DcmSegmentation* raw = nullptr;
  loaded = DcmSegmentation::loadDataset(dataset, raw);
  s.doc.reset(raw);
  if (loaded.bad() || !s.doc)
    throw Error(FileLoc(path), "not a DICOM SEG that DCMTK's dcmseg can read: " + text(loaded));
  if (s.doc->getSegmentationType() == DcmSegTypes::ST_FRACTIONAL && s.most == 0)
    throw Error(FileLoc(path), "a fractional SEG with no Maximum Fractional Value");
  DcmSegmentation& seg = *s.doc;
  s.frames = seg.getNumberOfFrames();
  s.segments = seg.getNumberOfSegments();
  if (rows == 0 || cols == 0) throw Error(FileLoc(path), "a SEG of frames with no pixels");
  if (s.frames == 0) throw Error(FileLoc(path), "a SEG with no frames");
  if (s.frames > static_cast<std::size_t>(frames))
    throw Error(FileLoc(path), "functional groups for " + std::to_string(s.frames) +
                                   " frames, but Number of Frames " + std::to_string(frames));
  if (s.segments == 0) throw Error(FileLoc(path), "a SEG with no segments");
  FGInterface& fgs = seg.getFunctionalGroups();

  // One orientation and one pixel spacing for all frames (shared, or the same in every frame).
  glm::dvec3 row(0), col(0);
  double spacing_row = 0, spacing_col = 0, between = 0;
  std::vector<glm::dvec3> position(s.frames);
  s.slice.resize(s.frames);
  s.segment.resize(s.frames);
  for (std::size_t f = 0; f < s.frames; ++f) {
    const std::string frame = "frame " + std::to_string(f + 1);
    auto* po = group<FGPlaneOrientationPatient>(fgs, f, DcmFGTypes::EFG_PLANEORIENTPATIENT);
    glm::dvec3 r, c;
    if (!po || po->getImageOrientationPatient(r.x, r.y, r.z, c.x, c.y, c.z).bad())
      throw Error(FileLoc(path), frame + " has no Plane Orientation (Patient)");
    auto* pm = group<FGPixelMeasures>(fgs, f, DcmFGTypes::EFG_PIXELMEASURES);
    double sr = 0, sc = 0, sb = 0;
    if (!pm || pm->getPixelSpacing(sr, 0).bad() || pm->getPixelSpacing(sc, 1).bad())
      throw Error(FileLoc(path), frame + " has no Pixel Spacing (Pixel Measures)");
    if (pm->getSpacingBetweenSlices(sb).bad()) sb = 0;
    auto* pp = group<FGPlanePosPatient>(fgs, f, DcmFGTypes::EFG_PLANEPOSPATIENT);
    if (!pp || pp->getImagePositionPatient(position[f].x, position[f].y, position[f].z).bad())
      throw Error(FileLoc(path), frame + " has no Plane Position (Patient)");
    auto* sg = group<FGSegmentation>(fgs, f, DcmFGTypes::EFG_SEGMENTATION);
    if (!sg || sg->getReferencedSegmentNumber(s.segment[f]).bad() || s.segment[f] == 0 ||
        s.segment[f] > s.segments)
      throw Error(FileLoc(path), frame + " names no segment of the " + std::to_string(s.segments) +
                                     " (Segment Identification)");
    if (!(std::isfinite(sr) && std::isfinite(sc) && sr >= 1e-4 && sc >= 1e-4 && sr < 1e4 &&
          sc < 1e4))
      throw Error(FileLoc(path),
                  frame + " has a pixel spacing of " + mm(sr) + " x " + mm(sc) + " mm");
    const auto finite = [](const glm::dvec3& v, double bound) {
      return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) &&
             glm::length(v) < bound;
    };
    if (!finite(position[f], 1e7))
      throw Error(FileLoc(path), frame +
                                     "'s Plane Position (Patient) is not a finite position "
                                     "within 10 km");
    if (!finite(r, 2) || !finite(c, 2))
      throw Error(FileLoc(path), frame + "'s orientation is not finite");
    const double lr = glm::length(r), lc = glm::length(c);
    if (!(std::abs(lr - 1) < 1e-3 && std::abs(lc - 1) < 1e-3 && std::abs(glm::dot(r, c)) < 1e-3))
      throw Error(FileLoc(path), frame + "'s orientation is not two unit vectors at right angles");
    if (f == 0) {
      row = r / lr, col = c / lc, spacing_row = sr, spacing_col = sc, between = sb;
    } else if (glm::length(r / lr - row) > 1e-4 || glm::length(c / lc - col) > 1e-4 ||
               std::abs(sr - spacing_row) > 1e-6 || std::abs(sc - spacing_col) > 1e-6) {
      throw Error(FileLoc(path),
                  frame +
                      " lies at another orientation or pixel spacing than frame 1: Fabrica "
                      "reads a SEG whose frames are slices of one volume");
    }
  }
  // The slices: frames ordered along the normal; each frame's in-plane origin the same.
  const glm::dvec3 normal = glm::cross(row, col);
  std::vector<double> along(s.frames);
  for (std::size_t f = 0; f < s.frames; ++f) along[f] = glm::dot(position[f], normal);
  const std::size_t first =
      static_cast<std::size_t>(std::min_element(along.begin(), along.end()) - along.begin());
  const double lo = along[first], hi = *std::max_element(along.begin(), along.end());
  for (std::size_t f = 0; f < s.frames; ++f) {
    const glm::dvec3 off = position[f] - position[first] - (along[f] - lo) * normal;
    if (glm::length(off) > 1e-3 * std::max({spacing_row, spacing_col, 1.0}))
      throw Error(FileLoc(path), "frame " + std::to_string(f + 1) + " is " + mm(glm::length(off)) +
                                     " mm off the stack of frame " + std::to_string(first + 1) +
                                     ": Fabrica reads a SEG whose frames are slices of one volume");
  }
  // Slice spacing: Spacing Between Slices where given, else the smallest gap between frames'
  // planes; every plane a whole number of it from the first.
  std::vector<double> planes(along);
  std::sort(planes.begin(), planes.end());
  double gap = 0;
  for (std::size_t k = 1; k < planes.size(); ++k)
    if (planes[k] - planes[k - 1] > 1e-4 && (gap == 0 || planes[k] - planes[k - 1] < gap))
      gap = planes[k] - planes[k - 1];
  const double step = between > 0 && std::isfinite(between) ? between : gap > 0 ? gap : 1.0;
  if (!(step >= 1e-4 && step < 1e4)) throw Error(FileLoc(path), "slices " + mm(step) + " mm apart");
  if (!((hi - lo) / step < 1e6))
    throw Error(FileLoc(path), "frames " + mm(hi - lo) + " mm apart, " + mm(step) +
                                   " mm between slices: more slices than Fabrica reads");
  for (std::size_t f = 0; f < s.frames; ++f) {
    const double k = (along[f] - lo) / step;
    if (std::abs(k - std::round(k)) > 0.01)
      throw Error(FileLoc(path), "frame " + std::to_string(f + 1) + " lies " + mm(along[f] - lo) +
                                     " mm from the first plane, not a whole number of the " +
                                     mm(step) + " mm between slices");
    s.slice[f] = static_cast<std::int64_t>(std::llround(k));
  }
  const std::int64_t slices = static_cast<std::int64_t>(std::llround((hi - lo) / step)) + 1;
  s.grid.size = {cols, rows, slices};
  if (static_cast<long double>(cols) * rows * slices > static_cast<long double>(max_voxels()))
    throw Error(FileLoc(path), "a SEG of " + std::to_string(cols) + " x " + std::to_string(rows) +
                                   " x " + std::to_string(slices) +
                                   " voxels, more than this machine's memory allows");
  s.grid.spacing = {spacing_col, spacing_row, step};
  s.grid.origin = lps_to_ras(position[first]);
  s.grid.direction = glm::dmat3(lps_to_ras(row), lps_to_ras(col), lps_to_ras(normal));

  // Names and colours.
  s.table.source = path;
  for (std::size_t n = 1; n <= s.segments; ++n) {
    DcmSegment* segment = seg.getSegment(n);
    if (!segment) continue;
    OFString label;
    if (segment->getSegmentLabel(label).good() && !label.empty())
      s.table.names[static_cast<std::int64_t>(n)] = label.c_str();
    Uint16 L = 0, a = 0, b = 0;
    if (segment->getRecommendedDisplayCIELabValue(L, a, b).good()) {
      double rgb[3];
      IODCIELabUtil::dicomLab2RGB(rgb[0], rgb[1], rgb[2], L, a, b);
      std::array<std::uint8_t, 3> c;
      for (int i = 0; i < 3; ++i)
        c[i] = static_cast<std::uint8_t>(std::lround(std::clamp(rgb[i], 0.0, 1.0) * 255));
      s.table.colours[static_cast<std::int64_t>(n)] = c;
    }
  }
  return s;
}

}  // namespace

std::optional<fs::path> dicom_seg(const fs::path& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    if (is_seg_file(path)) return path;
    return std::nullopt;
  }
  if (!fs::is_directory(path, ec)) return std::nullopt;
  std::optional<fs::path> found;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    if (!is_seg_file(e.path())) continue;
    if (found)
      throw Error(FileLoc(path), "folder holds two DICOM SEGs (" + found->filename().string() +
                                     ", " + e.path().filename().string() +
                                     "): name the one to read");
    found = e.path();
  }
  return found;
}

ImageInfo read_dicom_seg_info(const fs::path& path) {
  const Seg s = open_seg(path);
  ImageInfo info;
  info.path = path;
  info.grid = s.grid;
  info.component = s.doc->getSegmentationType() == DcmSegTypes::ST_FRACTIONAL ? "uint8" : "bit";
  info.integral = true;
  return info;
}

LabelVolume read_dicom_seg_labels(const fs::path& path, const ReadOptions& options) {
  Seg s = open_seg(path);
  DcmSegmentation& seg = *s.doc;
  const bool fractional = seg.getSegmentationType() == DcmSegTypes::ST_FRACTIONAL;
  const unsigned most = s.most;
  const std::size_t cols = static_cast<std::size_t>(s.grid.size[0]);
  const std::size_t rows = static_cast<std::size_t>(s.grid.size[1]);
  const std::size_t plane = cols * rows;
  const std::size_t voxels = plane * static_cast<std::size_t>(s.grid.size[2]);
  // Each segment into the first layer where it overlaps none of the segments already there.
  std::vector<std::vector<std::int32_t>> layers;
  std::vector<std::size_t> layer_of(s.segments + 1, 0);
  std::vector<std::vector<std::size_t>> frames_of(s.segments + 1);
  for (std::size_t f = 0; f < s.frames; ++f) frames_of[s.segment[f]].push_back(f);
  std::vector<std::uint8_t> inside(plane);
  // Frame f's pixels from the file's pixel data (its size checked in open_seg()), not through
  // dcmseg's own frames, which a Number of Frames smaller than its functional groups leaves
  // short.
  auto frame_mask = [&](std::size_t f) {
    if (fractional) {
      const Uint8* at = s.pixels + f * plane;
      for (std::size_t p = 0; p < plane; ++p) inside[p] = 2u * at[p] >= most;
    } else {
      const std::size_t first = f * plane;
      for (std::size_t p = 0; p < plane; ++p)
        inside[p] = (s.pixels[(first + p) / 8] >> ((first + p) % 8)) & 1;
    }
  };
  for (std::size_t n = 1; n <= s.segments; ++n) {
    std::size_t layer = 0;
    for (;; ++layer) {
      if (layer == layers.size()) {
        layers.push_back(huge_vector<std::int32_t>(voxels));
        std::fill(layers.back().begin(), layers.back().end(), 0);
      }
      bool overlaps = false;
      for (std::size_t f : frames_of[n]) {
        frame_mask(f);
        const std::int32_t* at =
            layers[layer].data() + static_cast<std::size_t>(s.slice[f]) * plane;
        for (std::size_t p = 0; p < plane && !overlaps; ++p) overlaps = inside[p] && at[p] != 0;
        if (overlaps) break;
      }
      if (!overlaps) break;
    }
    if (layer >= static_cast<std::size_t>(INT32_MAX / kLayerStride))
      throw Error(FileLoc(path), "segments overlapping in more layers than Fabrica numbers");
    layer_of[n] = layer;
    for (std::size_t f : frames_of[n]) {
      frame_mask(f);
      std::int32_t* at = layers[layer].data() + static_cast<std::size_t>(s.slice[f]) * plane;
      for (std::size_t p = 0; p < plane; ++p)
        if (inside[p]) at[p] = static_cast<std::int32_t>(n);
    }
    if (options.progress) options.progress(double(n) / double(s.segments));
  }
  LabelVolume v;
  v.path = path;
  v.grid = s.grid;
  if (layers.size() == 1) {
    v.labels = std::move(layers.front());
    v.table = std::move(s.table);
    return v;
  }
  // Layered: layer k's segment n is label k * kLayerStride + n; `labels` the lowest layer's.
  LabelTable table;
  table.source = s.table.source;
  for (std::size_t n = 1; n <= s.segments; ++n) {
    const std::int64_t id = static_cast<std::int64_t>(layer_of[n]) * kLayerStride + n;
    if (const auto it = s.table.names.find(n); it != s.table.names.end())
      table.names[id] = it->second;
    if (const auto it = s.table.colours.find(n); it != s.table.colours.end())
      table.colours[id] = it->second;
  }
  for (std::size_t k = 0; k < layers.size(); ++k)
    for (auto& x : layers[k])
      if (x) x += static_cast<std::int32_t>(k * kLayerStride);
  v.labels = lowest_layer_labels(layers, voxels);
  v.layers = std::move(layers);
  v.table = std::move(table);
  return v;
}

}  // namespace fabrica::detail
