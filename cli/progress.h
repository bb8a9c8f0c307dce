#pragma once
// A progress bar on stderr when it is a terminal; silent otherwise.

#include <chrono>
#include <string>

namespace fabrica::cli {

class ProgressBar {
 public:
  // `enabled` false (--quiet, or stderr not a terminal) makes every call a no-op.
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  void update(double fraction);
  void finish();
  // True when stderr is a terminal.
  static bool terminal();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  int last_permille_ = -1;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace fabrica::cli
