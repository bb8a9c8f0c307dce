#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace fabrica::cli {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)),
      enabled_(enabled && terminal()),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

bool ProgressBar::terminal() { return ::isatty(2) == 1; }

void ProgressBar::update(double fraction) {
  if (!enabled_) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int permille = static_cast<int>(fraction * 1000);
  auto now = std::chrono::steady_clock::now();
  if (last_permille_ < 0) start_ = now;  // the clock starts with the work, not the bar
  if (permille == last_permille_ ||
      (drawn_ && now - last_ < std::chrono::milliseconds(100) && permille < 1000))
    return;
  last_permille_ = permille;
  last_ = now;
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  double elapsed = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "\r%-24.24s [%s] %5.1f%% %6.1fs", label_.c_str(), bar.c_str(),
               fraction * 100, elapsed);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (enabled_ && drawn_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }
  drawn_ = false;
}

}  // namespace fabrica::cli
