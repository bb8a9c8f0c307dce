#pragma once
// Outputs that appear whole or not at all: everything is written under a temporary name
// beside the destination and renamed into place on commit(), so a failure never leaves a
// half-written file or clobbers a good one. The temporaries are registered (interrupt.h): an
// interrupted process removes them too.

#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

namespace fabrica {

class RegisteredTemporary;  // interrupt.h

// One output file. The temporary file is created by the constructor (so an unwritable
// destination fails before any work is done) and removed if commit() is never reached. A
// destination that is a symbolic link to a file is written through (the file replaced, the link
// kept); one that is a device, a FIFO or a socket is refused, not replaced by a regular file.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path destination);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  const std::filesystem::path& destination() const { return dest_; }
  // Flushes, checks for write errors and renames onto the destination. Throws Error.
  void commit();

 private:
  std::filesystem::path dest_, tmp_;
  std::unique_ptr<RegisteredTemporary> registered_;  // removed on an interruption
  std::ofstream out_;
  bool done_ = false;
};

// A folder of outputs: files are written into a temporary folder beside the destination (inside
// it, when it exists: on its file system, which may be another than its parent's);
// commit() moves them into the destination folder (created if needed), replacing files of
// the same name and leaving other files there alone. A new folder appears whole; into an
// existing one the files move one by one, `last` (the file that names the others) last, so an
// interrupted commit never leaves that file pointing at files that did not arrive. An existing
// destination is locked (flock) while the object lives: a second writer is refused at once.
class AtomicFolder {
 public:
  explicit AtomicFolder(std::filesystem::path destination);
  ~AtomicFolder();
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  // Where to write the file that will be `name` in the destination folder.
  std::filesystem::path staging_path(const std::string& name) const { return tmp_ / name; }
  const std::filesystem::path& destination() const { return dest_; }
  void commit(const std::string& last = "");

 private:
  std::filesystem::path dest_, tmp_;
  std::unique_ptr<RegisteredTemporary> registered_;  // removed on an interruption
  int lock_fd_ = -1;  // an existing destination's, flock()ed while this lives
  bool done_ = false;
};

// Inputs are read only from regular files: a FIFO would block for ever and a device such as
// /dev/zero never ends. Throws Error naming `path` when it does not exist ("no such file"), or
// is a folder (unless `folder` is true, for a DICOM series or a folder of masks), a FIFO, a
// device, a socket or anything else but a regular file. Symbolic links are followed.
void check_input_file(const std::filesystem::path& path, bool folder = false);

// Refuses to write `output` where it would replace one of `inputs` (the same file by any path,
// links included): Error naming the output, before any work.
void check_not_an_input(const std::filesystem::path& output,
                        const std::vector<std::filesystem::path>& inputs);

// A file name made safe from a label or structure name: ASCII letters, digits, '-', '_' and
// (with `dots`) '.' kept; every other run of characters between kept ones becomes '_', at
// either end none. Without `dots` (a part of a longer name, as the exporters' layer files)
// trailing '_' are dropped too. At most `longest` characters; never "." or ".."; what is left
// of nothing is `empty`.
std::string safe_file_name(const std::string& name, bool dots = true,
                           std::size_t longest = std::string::npos, const std::string& empty = "_");

}  // namespace fabrica
