#pragma once
// Third-party readers (niftilib, GDCM, CGAL's ImageIO) print to stderr on their own; Fabrica
// reports one line of its own instead, so their chatter is held back while a file is read.
#include <unistd.h>

#include <cstdio>

namespace fabrica::detail {

class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    if (std::FILE* null = std::fopen("/dev/null", "w")) {
      ::dup2(::fileno(null), 2);
      std::fclose(null);
    }
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace fabrica::detail
