// Interrupting fabrica (interrupt.h): SIGTERM during an extraction leaves no hidden temporary,
// and during `export pov --render` also no POV-Ray running on and no picture written after.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path fresh(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_interrupt_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// fabrica with `args`, its stderr into `err`.
pid_t start(const std::vector<std::string>& args, const fs::path& err) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// Waits until `ready` holds (polled every 20 ms) or 60 s pass; whether it held.
template <class Fn>
bool wait_for(Fn&& ready) {
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// The hidden temporaries in `dir` (AtomicFile's and AtomicFolder's ".NAME.tmp-PID-N").
std::size_t temporaries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    n += e.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

// The children of process `parent`, from /proc.
std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    // pid (comm) state ppid ...: the command may hold spaces, so after the last ')'.
    std::istringstream rest(line.substr(line.rfind(')') + 1));
    std::string state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Ends `pid` with SIGTERM; its exit status as waitpid gives it.
int terminate(pid_t pid) {
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(Interrupt, AnInterruptedExtractionLeavesNoTemporary) {
  const fs::path d = fresh("extract");
  const pid_t pid =
      start({FABRICA_BIN, "extract", FABRICA_AAL, "--all-labels", "-o", (d / "labels").string()},
            d / "err.txt");
  // Its temporary folder is made before the work starts.
  ASSERT_TRUE(wait_for([&] { return temporaries(d) > 0; }));
  const int status = terminate(pid);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by the signal itself, not by Fabrica";
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_EQ(temporaries(d), 0u);
  EXPECT_FALSE(fs::exists(d / "labels"));
  EXPECT_NE(slurp(d / "err.txt").find("fabrica: interrupted (SIGTERM)"), std::string::npos)
      << slurp(d / "err.txt");
  fs::remove_all(d);
}

TEST(Interrupt, AnInterruptedPovRayRenderEndsPovRayToo) {
  const fs::path d = fresh("pov");
  const pid_t pid =
      start({FABRICA_BIN, "export", "pov", std::string(FABRICA_SCENES) + "/brain.toml", "-o",
             (d / "pov").string(), "--render", (d / "out.png").string()},
            d / "err.txt");
  std::vector<pid_t> povray;
  ASSERT_TRUE(wait_for([&] { return !(povray = children_of(pid)).empty(); }))
      << slurp(d / "err.txt");
  std::this_thread::sleep_for(300ms);  // POV-Ray under way
  const int status = terminate(pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  for (pid_t child : povray)
    EXPECT_FALSE(fs::exists("/proc/" + std::to_string(child))) << "POV-Ray still running";
  std::this_thread::sleep_for(500ms);
  EXPECT_FALSE(fs::exists(d / "out.png"));
  EXPECT_EQ(temporaries(d), 0u);
  fs::remove_all(d);
}

}  // namespace
