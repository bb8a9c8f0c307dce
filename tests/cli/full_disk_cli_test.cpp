// Outputs on a full disk, as a file size limit makes one (RLIMIT_FSIZE, SIGXFSZ ignored: each
// write past it fails with EFBIG, as it would with ENOSPC): an error line naming the output the
// user asked for, a non-zero exit, and the old output left as it was.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_full_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// fabrica with `args` and files limited to `bytes`; its exit status and its stderr.
std::pair<int, std::string> run_limited(const std::vector<std::string>& args, rlim_t bytes,
                                        const fs::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);  // ignored across exec: a write past the limit fails instead
    const rlimit limit{bytes, bytes};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(err)};
}

TEST(FullDisk, AMeshThatDoesNotFitLeavesTheOldOne) {
  const fs::path d = fresh("mesh");
  const fs::path out = d / "h.obj";
  std::ofstream(out) << "# the old mesh\n";
  const auto [code, err] = run_limited({FABRICA_BIN, "extract", FABRICA_AAL, "--label",
                                        "Hippocampus_L", "--mesh", "-o", out.string()},
                                       64 * 1024, d / "err.txt");
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find(out.string()), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(slurp(out), "# the old mesh\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 2)
      << "no temporary left";
  fs::remove_all(d);
}

TEST(FullDisk, APovRayExportNamesItsOwnFileNotATemporary) {
  const fs::path d = fresh("pov");
  const auto [code, err] =
      run_limited({FABRICA_BIN, "export", "pov", std::string(FABRICA_SCENES) + "/brain.toml", "-o",
                   (d / "pov").string()},
                  256 * 1024, d / "err.txt");
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find((d / "pov").string() + "/"), std::string::npos) << err;
  EXPECT_NE(err.find("write failed (disk full?)"), std::string::npos) << err;
  EXPECT_EQ(err.find(".tmp-"), std::string::npos) << "names a temporary: " << err;
  EXPECT_FALSE(fs::exists(d / "pov"));
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1)
      << "no temporary left";
  fs::remove_all(d);
}

}  // namespace
