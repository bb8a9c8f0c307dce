#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/interrupt.h"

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

// The message of what `fn` throws (empty if it throws nothing).
template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Files, InputsMustBeRegularFiles) {
  fs::path d = fresh_dir("inputs");
  std::ofstream(d / "a.ply") << "ply";
  ASSERT_EQ(::mkfifo((d / "pipe.nii").c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", d / "zero.obj");
  EXPECT_EQ(error_of([&] { check_input_file(d / "a.ply"); }), "");
  EXPECT_NE(error_of([&] { check_input_file(d / "pipe.nii"); }).find("is a FIFO"),
            std::string::npos);
  const std::string zero = error_of([&] { check_input_file(d / "zero.obj"); });
  EXPECT_NE(zero.find("zero.obj"), std::string::npos) << zero;
  EXPECT_NE(zero.find("is a character device, not a regular file"), std::string::npos) << zero;
  EXPECT_NE(error_of([&] { check_input_file(d); }).find("is a folder"), std::string::npos);
  EXPECT_EQ(error_of([&] { check_input_file(d, /*folder=*/true); }), "");
  EXPECT_NE(error_of([&] { check_input_file(d / "none.ply"); }).find("no such file"),
            std::string::npos);
  fs::remove_all(d);
}

TEST(Files, AnOutputThatIsAnInputIsRefused) {
  fs::path d = fresh_dir("same");
  std::ofstream(d / "in.nii") << "voxels";
  fs::create_symlink(d / "in.nii", d / "link.nii");
  fs::create_hard_link(d / "in.nii", d / "hard.nii");
  for (const char* out : {"in.nii", "link.nii", "hard.nii"}) {
    const std::string e = error_of([&] { check_not_an_input(d / out, {d / "in.nii"}); });
    EXPECT_NE(e.find("cannot write: it is the input"), std::string::npos) << out << ": " << e;
  }
  std::ofstream(d / "other.nii") << "other";
  EXPECT_EQ(error_of([&] { check_not_an_input(d / "other.nii", {d / "in.nii"}); }), "");
  EXPECT_EQ(error_of([&] { check_not_an_input(d / "new.ply", {d / "in.nii"}); }), "");
  fs::remove_all(d);
}

TEST(AtomicFile, ADeviceOrAFifoIsNotReplaced) {
  fs::path d = fresh_dir("special");
  ASSERT_EQ(::mkfifo((d / "pipe.png").c_str(), 0600), 0);
  EXPECT_NE(error_of([&] { AtomicFile f(d / "pipe.png"); }).find("is a FIFO"), std::string::npos);
  EXPECT_TRUE(fs::is_fifo(d / "pipe.png"));
  fs::create_symlink("/dev/null", d / "null.png");
  EXPECT_NE(error_of([&] { AtomicFile f(d / "null.png"); }).find("is a character device"),
            std::string::npos);
  EXPECT_TRUE(fs::is_symlink(d / "null.png"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  fs::remove_all(d);
}

TEST(AtomicFile, ALinkToAFileIsWrittenThrough) {
  fs::path d = fresh_dir("link");
  std::ofstream(d / "real.txt") << "old";
  fs::create_symlink(d / "real.txt", d / "out.txt");
  {
    AtomicFile f(d / "out.txt");
    f.stream() << "new";
    f.commit();
  }
  EXPECT_TRUE(fs::is_symlink(d / "out.txt"));
  EXPECT_EQ(slurp(d / "real.txt"), "new");
  fs::remove_all(d);
}

// A link whose file is not there yet (a relative one, through a second link): the file is made
// where the links lead, and the links stay. A loop of links is refused in one line.
TEST(AtomicFile, ALinkToAMissingFileMakesIt) {
  fs::path d = fresh_dir("dangling");
  fs::create_directories(d / "real");
  fs::create_symlink("real/new.txt", d / "first.txt");
  fs::create_symlink("first.txt", d / "out.txt");
  {
    AtomicFile f(d / "out.txt");
    f.stream() << "new";
    f.commit();
  }
  EXPECT_TRUE(fs::is_symlink(d / "out.txt"));
  EXPECT_TRUE(fs::is_symlink(d / "first.txt"));
  EXPECT_EQ(slurp(d / "real" / "new.txt"), "new");
  fs::create_symlink("loop_b.txt", d / "loop_a.txt");
  fs::create_symlink("loop_a.txt", d / "loop_b.txt");
  EXPECT_NE(error_of([&] { AtomicFile f(d / "loop_a.txt"); }).find("too many levels of links"),
            std::string::npos);
  EXPECT_TRUE(fs::is_symlink(d / "loop_a.txt"));
  fs::remove_all(d);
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

// Into an existing folder (a mount point, perhaps) the files are staged inside it, so that
// they are renamed within one file system; nothing of the staging is left.
TEST(AtomicFolder, AnExistingFolderIsStagedInsideIt) {
  fs::path d = fresh_dir("staged");
  fs::create_directories(d / "out");
  {
    AtomicFolder f(d / "out");
    EXPECT_EQ(f.staging_path("a.txt").parent_path().parent_path(), d / "out");
    std::ofstream(f.staging_path("a.txt")) << "a";
    f.commit();
  }
  EXPECT_EQ(slurp(d / "out" / "a.txt"), "a");
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "out"), fs::directory_iterator()), 1);
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
  {
    AtomicFolder f(d / "new");  // a new folder: staged beside it, renamed whole
    EXPECT_EQ(f.staging_path("b.txt").parent_path().parent_path(), d);
    std::ofstream(f.staging_path("b.txt")) << "b";
    f.commit();
  }
  EXPECT_EQ(slurp(d / "new" / "b.txt"), "b");
  fs::remove_all(d);
}

// Two writers into one folder at once mixed their files: the second is refused while the
// first lives, and may write once it is gone.
TEST(AtomicFolder, ASecondWriterIntoOneFolderIsRefused) {
  fs::path d = fresh_dir("locked");
  fs::create_directories(d / "out");
  {
    AtomicFolder first(d / "out");
    EXPECT_NE(error_of([&] {
                AtomicFolder second(d / "out");
              }).find("cannot write: another process is writing into this folder"),
              std::string::npos);
  }
  EXPECT_EQ(error_of([&] { AtomicFolder again(d / "out"); }), "");
  fs::remove_all(d);
}

// An interruption during a commit waits for it to end: in a child that handles interruptions,
// a SIGTERM sent from inside a CommitSection ends the process only after the section.
TEST(Interruptions, ACommitUnderWayIsFinishedFirst) {
  fs::path d = fresh_dir("commit");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    handle_interruptions();
    {
      const CommitSection section;
      ::kill(::getpid(), SIGTERM);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      std::ofstream(d / "committed") << "yes";
    }
    std::this_thread::sleep_for(std::chrono::seconds(20));
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_TRUE(fs::exists(d / "committed"));
  fs::remove_all(d);
}

TEST(Files, SafeFileNames) {
  EXPECT_EQ(safe_file_name("Hippocampus_L"), "Hippocampus_L");
  EXPECT_EQ(safe_file_name("Left kidney"), "Left_kidney");
  EXPECT_EQ(safe_file_name("../../etc/passwd"), "_.._.._etc_passwd");
  EXPECT_EQ(safe_file_name(".."), "_..");
  EXPECT_EQ(safe_file_name(""), "_");
  EXPECT_EQ(safe_file_name("Kidney \xc3\xa9"), "Kidney");  // ASCII only, whatever the locale
  // As the exporters name a layer's files: no dots, at most 40 characters, "object" for none.
  EXPECT_EQ(safe_file_name("../../etc/passwd", false, 40, "object"), "etc_passwd");
  EXPECT_EQ(safe_file_name("\"; system(1)", false, 40, "object"), "system_1");
  EXPECT_EQ(safe_file_name("...", false, 40, "object"), "object");
  EXPECT_EQ(safe_file_name("Hippocampus_", false, 40, "object"), "Hippocampus");
  EXPECT_EQ(safe_file_name("___", false, 40, "object"), "object");
  EXPECT_EQ(safe_file_name("Hippocampus_"), "Hippocampus_");  // a file name keeps its own
  EXPECT_EQ(safe_file_name(std::string(39, 'a') + " b", false, 40, "object"), std::string(39, 'a'));
  EXPECT_EQ(safe_file_name(std::string(50, 'a'), false, 40, "object"), std::string(40, 'a'));
}

TEST(Errors, MessagesAreOneLineWithTheLocation) {
  Error e(FileLoc("scene.toml", 12, 7), "bad\nvalue   here");
  EXPECT_STREQ(e.what(), "scene.toml:12:7: bad value here");
}

}  // namespace
}  // namespace fabrica
