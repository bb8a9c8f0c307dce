#pragma once
// Typed errors that carry where in which input something is wrong. Library code throws
// them; only main() turns them into a message and an exit code.

#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>

namespace fabrica {

// A place in an input: a file and, where known, a 1-based line and column (0 = unknown).
struct FileLoc {
  std::string file;
  int line = 0;
  int column = 0;

  FileLoc() = default;
  FileLoc(const std::filesystem::path& f, int l = 0, int c = 0)
      : file(f.string()), line(l), column(c) {}
  // "file", "file:12" or "file:12:7".
  std::string str() const;
};
std::ostream& operator<<(std::ostream& os, const FileLoc& loc);

// An input that cannot be used. what() is one line: "file:line:column: reason".
class Error : public std::runtime_error {
 public:
  Error(FileLoc loc, const std::string& reason);
  const FileLoc& loc() const { return loc_; }
  const std::string& reason() const { return reason_; }

 private:
  FileLoc loc_;
  std::string reason_;
};

// Collapses whitespace runs (including newlines) to single spaces and trims, so that a
// message from a third-party library fits on one line.
std::string one_line(const std::string& text);

}  // namespace fabrica
