#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_files_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, AnUncommittedFileLeavesTheOldOneAndNoTemporary) {
  fs::path d = fresh_dir("uncommitted");
  std::ofstream(d / "out.txt") << "good";
  {
    AtomicFile f(d / "out.txt");
    f.stream() << "half";
  }
  EXPECT_EQ(slurp(d / "out.txt"), "good");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
  {
    AtomicFile f(d / "out.txt");
    f.stream() << "new";
    f.commit();
  }
  EXPECT_EQ(slurp(d / "out.txt"), "new");
  fs::remove_all(d);
}

TEST(AtomicFile, AnUnwritableDestinationFailsAtOnce) {
  EXPECT_THROW(AtomicFile("/nonexistent-fabrica/out.ply"), Error);
  EXPECT_THROW(AtomicFile("/etc/hostname/out.ply"), Error);
}

TEST(AtomicFolder, CommitMovesFilesInAndKeepsOthers) {
  fs::path d = fresh_dir("folder");
  std::ofstream(d / "keep.txt") << "k";
  {
    AtomicFolder f(d);
    std::ofstream(f.staging_path("a.ply")) << "a";
  }
  EXPECT_FALSE(fs::exists(d / "a.ply"));
  {
    AtomicFolder f(d);
    std::ofstream(f.staging_path("a.ply")) << "a";
    f.commit();
  }
  EXPECT_EQ(slurp(d / "a.ply"), "a");
  EXPECT_EQ(slurp(d / "keep.txt"), "k");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 2);
  fs::remove_all(d);
}

TEST(Files, SafeFileNames) {
  EXPECT_EQ(safe_file_name("Hippocampus_L"), "Hippocampus_L");
  EXPECT_EQ(safe_file_name("Left kidney"), "Left_kidney");
  EXPECT_EQ(safe_file_name("../../etc/passwd"), "_.._.._etc_passwd");
  EXPECT_EQ(safe_file_name(".."), "_..");
  EXPECT_EQ(safe_file_name(""), "_");
}

TEST(Errors, MessagesAreOneLineWithTheLocation) {
  Error e(FileLoc("scene.toml", 12, 7), "bad\nvalue   here");
  EXPECT_STREQ(e.what(), "scene.toml:12:7: bad value here");
}

}  // namespace
}  // namespace fabrica
