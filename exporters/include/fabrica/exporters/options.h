#pragma once
// What the exporters take beside the Frame (illustrate/frame.h) they write: the frame holds the
// view, the image size, the background, the light, the objects' names and roles and the layers.

#include <string>

namespace fabrica::exporters {

struct ExportOptions {
  std::string title;  // the scene file's name, for headers, comments and the page's title
  double dpi = 300;   // SVG and PDF: the page is width / dpi by height / dpi inches
  // SVG and PDF: each object's silhouette disks chained into stroked, smoothed lines (one path
  // each, the line's width that of the disks it passes), not drawn as ellipses one by one.
  bool merge_silhouettes = false;
};

}  // namespace fabrica::exporters
