#include "nifti_writer.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>

extern char** environ;

namespace fabrica::test {

void write_nifti(const std::filesystem::path& path, const NiftiSpec& spec) {
  char h[352] = {};
  auto put = [&](int off, const void* v, std::size_t n) { std::memcpy(h + off, v, n); };
  int sizeof_hdr = 348;
  put(0, &sizeof_hdr, 4);
  short dim[8] = {static_cast<short>(spec.dims.size()), 1, 1, 1, 1, 1, 1, 1};
  for (std::size_t n = 0; n < spec.dims.size(); ++n) dim[n + 1] = static_cast<short>(spec.dims[n]);
  put(40, dim, sizeof dim);
  short bitpix = spec.datatype == 2 ? 8 : spec.datatype == 4 ? 16 : 32;
  put(70, &spec.datatype, 2);
  put(72, &bitpix, 2);
  float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  put(76, pixdim, sizeof pixdim);
  float vox_offset = 352;
  put(108, &vox_offset, 4);
  short qform = 0, sform = 0;
  put(252, &qform, 2);
  put(254, &sform, 2);
  put(344, "n+1\0", 4);
  std::ofstream out(path, std::ios::binary);
  out.write(h, sizeof h);
  out.write(spec.data.data(), static_cast<std::streamsize>(spec.data.size()));
}

namespace {
std::string slurp_fd(int fd) {
  std::string s;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
    s.append(buf, static_cast<std::size_t>(n));
  return s;
}
}  // namespace

ProcessResult run(const std::vector<std::string>& args, const std::vector<std::string>& extra_env) {
  // Output goes to temporary files, so a chatty child cannot fill a pipe and block.
  char out_name[] = "/tmp/fabrica_run_outXXXXXX", err_name[] = "/tmp/fabrica_run_errXXXXXX";
  int out_fd = ::mkstemp(out_name), err_fd = ::mkstemp(err_name);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_fd, 1);
  posix_spawn_file_actions_adddup2(&actions, err_fd, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_strings;
  // An extra entry replaces the variable of the same name.
  auto overridden = [&](const std::string& entry) {
    const std::string name = entry.substr(0, entry.find('=') + 1);
    for (const auto& x : extra_env)
      if (x.compare(0, name.size(), name) == 0) return true;
    return false;
  };
  for (char** e = environ; *e; ++e)
    if (!overridden(*e)) env_strings.emplace_back(*e);
  env_strings.insert(env_strings.end(), extra_env.begin(), extra_env.end());
  std::vector<char*> env;
  for (auto& e : env_strings) env.push_back(e.data());
  env.push_back(nullptr);
  pid_t pid = 0;
  ProcessResult r;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), env.data()) == 0) {
    int status = 0;
    struct rusage usage {};
    ::wait4(pid, &status, 0, &usage);
    r.minor_faults = usage.ru_minflt;
    r.peak_kb = usage.ru_maxrss;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  posix_spawn_file_actions_destroy(&actions);
  ::lseek(out_fd, 0, SEEK_SET);
  ::lseek(err_fd, 0, SEEK_SET);
  r.out = slurp_fd(out_fd);
  r.err = slurp_fd(err_fd);
  ::close(out_fd);
  ::close(err_fd);
  ::unlink(out_name);
  ::unlink(err_name);
  return r;
}

}  // namespace fabrica::test
