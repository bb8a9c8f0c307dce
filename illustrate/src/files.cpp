#include "fabrica/illustrate/files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/interrupt.h"

namespace fabrica {
namespace fs = std::filesystem;

namespace {

fs::path temporary_beside(const fs::path& dest) {
  static std::atomic<int> counter{0};
  fs::path dir = dest.parent_path();
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + string.
  std::string name(".");
  name.append(dest.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
  name.append("-").append(std::to_string(counter++));
  return dir.empty() ? fs::path(name) : dir / name;
}

// Asks the kernel to put a written file on disk before it is renamed into place, so a crash
// cannot leave a renamed but empty file. Best effort: a failure here is not an error.
void sync_file(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void check_destination_folder(const fs::path& dest) {
  fs::path dir = dest.parent_path();
  if (dir.empty()) return;
  std::error_code ec;
  if (!fs::exists(dir, ec))
    throw Error(FileLoc(dest), "cannot write: folder " + dir.string() + " does not exist");
  if (!fs::is_directory(dir, ec))
    throw Error(FileLoc(dest), "cannot write: " + dir.string() + " is not a folder");
}

// What a file that is not a regular one is, for a message.
std::string kind_of(fs::file_type t) {
  switch (t) {
    case fs::file_type::directory:
      return "a folder";
    case fs::file_type::fifo:
      return "a FIFO (named pipe)";
    case fs::file_type::character:
      return "a character device";
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

}  // namespace

void check_input_file(const fs::path& path, bool folder) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // links followed
  if (st.type() == fs::file_type::not_found || (ec && !fs::exists(st)))
    throw Error(FileLoc(path), folder ? "no such file or folder" : "no such file");
  if (st.type() == fs::file_type::regular) return;
  if (folder && st.type() == fs::file_type::directory) return;
  const std::string kind = kind_of(st.type());
  throw Error(FileLoc(path),
              "cannot read: " + (kind.rfind("not ", 0) == 0 ? kind : "is " + kind) +
                  (folder || st.type() == fs::file_type::directory ? "" : ", not a regular file"));
}

void check_not_an_input(const fs::path& output, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  if (!fs::exists(output, ec)) return;
  for (const fs::path& in : inputs)
    if (fs::equivalent(output, in, ec) && !ec)
      throw Error(FileLoc(output), "cannot write: it is the input " + in.string());
}

AtomicFile::AtomicFile(fs::path destination) : dest_(destination) {
  if (dest_.filename().empty()) throw Error(FileLoc(dest_), "cannot write: not a file name");
  std::error_code ec;
  if (fs::is_directory(dest_, ec)) throw Error(FileLoc(dest_), "cannot write: is a folder");
  // Written through a link to a file, so the link stays, also where the file it names is not
  // there yet (links followed to the end, at most 40 as the kernel does); never over a device
  // or a FIFO.
  for (int links = 0; fs::is_symlink(fs::symlink_status(dest_, ec)); ++links) {
    if (links == 40) throw Error(FileLoc(destination), "cannot write: too many levels of links");
    const fs::path target = fs::read_symlink(dest_, ec);
    if (ec) throw Error(FileLoc(destination), "cannot write: " + ec.message());
    dest_ = target.is_absolute() ? target : dest_.parent_path() / target;
  }
  if (dest_.filename().empty()) throw Error(FileLoc(destination), "cannot write: not a file name");
  if (const fs::file_status st = fs::status(dest_, ec);
      fs::exists(st) && st.type() != fs::file_type::regular)
    throw Error(FileLoc(dest_), "cannot write: is " + kind_of(st.type()) +
                                    ", which would be replaced by a regular file");
  check_destination_folder(dest_);
  tmp_ = temporary_beside(dest_);
  registered_ = std::make_unique<RegisteredTemporary>(tmp_);
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw Error(FileLoc(dest_), std::string("cannot write: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!done_) {
    out_.close();
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  const CommitSection section;  // not cut short by an interruption
  out_.flush();
  bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw Error(FileLoc(dest_), "write failed (disk full?)");
  sync_file(tmp_);
  std::error_code ec;
  fs::rename(tmp_, dest_, ec);
  if (ec) throw Error(FileLoc(dest_), "cannot write: " + ec.message());
  done_ = true;
}

AtomicFolder::AtomicFolder(fs::path destination) : dest_(std::move(destination)) {
  if (dest_.filename().empty()) dest_ = dest_.parent_path();
  std::error_code ec;
  if (fs::exists(dest_, ec) && !fs::is_directory(dest_, ec))
    throw Error(FileLoc(dest_), "cannot write: exists and is not a folder");
  check_destination_folder(dest_);
  // One writer at a time into an existing folder: two exports at once mixed their files (a
  // scene.pov with includes from the other run). The lock lasts as long as this object.
  if (fs::is_directory(dest_, ec)) {
    lock_fd_ = ::open(dest_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (lock_fd_ >= 0 && ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(lock_fd_);
      lock_fd_ = -1;
      if (e == EWOULDBLOCK)
        throw Error(FileLoc(dest_), "cannot write: another process is writing into this folder");
    }
  }
  // Into an existing folder the files are staged inside it, on its file system: beside it, a
  // folder that is a mount point could not take them ("Invalid cross-device link").
  tmp_ = fs::is_directory(dest_, ec) ? temporary_beside(dest_ / dest_.filename())
                                     : temporary_beside(dest_);
  registered_ = std::make_unique<RegisteredTemporary>(tmp_);
  if (!fs::create_directory(tmp_, ec) || ec)
    throw Error(FileLoc(dest_),
                "cannot write: " + (ec ? ec.message() : std::string("cannot create folder")));
}

AtomicFolder::~AtomicFolder() {
  if (!done_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);  // and with it the lock
}

void AtomicFolder::commit(const std::string& last) {
  const CommitSection section;  // not cut short by an interruption: never half the files
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(tmp_)) sync_file(entry.path());
  if (!fs::exists(dest_, ec)) {
    fs::rename(tmp_, dest_, ec);
    if (ec) throw Error(FileLoc(dest_), "cannot write: " + ec.message());
  } else {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(tmp_))
      if (entry.path().filename() != last) files.push_back(entry.path());
    if (!last.empty() && fs::exists(tmp_ / last)) files.push_back(tmp_ / last);
    for (const auto& f : files) {
      fs::rename(f, dest_ / f.filename(), ec);
      if (ec) throw Error(FileLoc(dest_ / f.filename()), "cannot write: " + ec.message());
    }
    fs::remove(tmp_, ec);
  }
  done_ = true;
}

std::string safe_file_name(const std::string& name, bool dots, std::size_t longest,
                           const std::string& empty) {
  std::string out;
  bool pending = false;
  for (unsigned char c : name) {
    const bool ascii_alnum =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (ascii_alnum || c == '-' || c == '_' || (dots && c == '.')) {
      if (pending && !out.empty()) out += '_';
      pending = false;
      out += static_cast<char>(c);
    } else {
      pending = true;
    }
  }
  if (out.size() > longest) out.resize(longest);
  if (!dots || out.size() == longest)
    while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.empty()) return empty;
  if (out.front() == '.') out.insert(out.begin(), '_');
  return out;
}

}  // namespace fabrica
