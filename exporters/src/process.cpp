#include "fabrica/exporters/process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/interrupt.h"

extern char** environ;

namespace fabrica {
namespace fs = std::filesystem;

std::optional<fs::path> find_program(const std::string& name) {
  if (name.empty()) return std::nullopt;
  auto runnable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  // Absolute, because the program may run in another folder than this one.
  if (name.find('/') != std::string::npos)
    return runnable(name) ? std::optional<fs::path>(fs::absolute(name)) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::string_view dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  while (!dirs.empty()) {
    const auto colon = dirs.find(':');
    const std::string_view dir = dirs.substr(0, colon);
    const fs::path p = fs::path(dir.empty() ? "." : std::string(dir)) / name;
    if (runnable(p)) return fs::absolute(p);
    if (colon == std::string_view::npos) break;
    dirs.remove_prefix(colon + 1);
  }
  return std::nullopt;
}

ProcessOutput run_process(const std::vector<std::string>& args, const fs::path& cwd,
                          const std::function<void(std::string_view)>& on_output,
                          const std::vector<std::string>& env) {
  if (args.empty()) throw Error(FileLoc("run_process"), "no program given");
  const FileLoc where(args[0]);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw Error(where, std::string("cannot make a pipe: ") + std::strerror(errno));
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  // This process's environment, with `env` added or replacing variables of the same name.
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string_view entry(*e);
    const std::string_view name = entry.substr(0, entry.find('=') + 1);
    bool replaced = false;
    for (const auto& x : env) replaced |= std::string_view(x).substr(0, name.size()) == name;
    if (!replaced) env_strings.emplace_back(entry);
  }
  env_strings.insert(env_strings.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  int failed = posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  failed = failed ? failed : posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  failed = failed ? failed : posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  // glibc 2.34+: nothing else this process has open reaches the child (files being written,
  // whether or not they were opened close-on-exec).
  failed = failed ? failed : posix_spawn_file_actions_addclosefrom_np(&actions, 3);
  // glibc 2.29+: the child changes folder before it runs the program.
  failed = failed ? failed : posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  // The child starts with the signals Fabrica blocks for its own handling (interrupt.h)
  // unblocked and at their defaults, so that it can be interrupted.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&defaults, sig);
  failed = failed ? failed : posix_spawnattr_setsigmask(&attributes, &child_signal_mask());
  failed = failed ? failed : posix_spawnattr_setsigdefault(&attributes, &defaults);
  failed = failed ? failed
                  : posix_spawnattr_setflags(&attributes,
                                             POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int spawned =
      failed ? failed : posix_spawn(&pid, argv[0], &actions, &attributes, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  ::close(fds[1]);
  if (spawned != 0) {
    ::close(fds[0]);
    throw Error(where, std::string("cannot start: ") + std::strerror(spawned));
  }
  const RegisteredChild registered(pid);  // ended with Fabrica on an interruption
  ProcessOutput result;
  int read_error = 0;
  try {
    char buffer[16384];
    for (;;) {
      const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) read_error = errno;
      if (n <= 0) break;
      const std::string_view piece(buffer, static_cast<std::size_t>(n));
      result.output.append(piece);
      if (on_output) on_output(piece);
    }
  } catch (...) {  // the callback threw: the child is still reaped
    ::close(fds[0]);
    ::kill(pid, SIGTERM);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    throw;
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(where, std::string("waitpid: ") + std::strerror(errno));
  if (read_error)
    throw Error(where, std::string("reading its output: ") + std::strerror(read_error));
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::function<void(std::string_view)> each_line(std::function<void(const std::string&)> on_line) {
  return [on_line = std::move(on_line), pending = std::string()](std::string_view piece) mutable {
    pending.append(piece);
    std::size_t start = 0;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      if (pending[i] != '\r' && pending[i] != '\n') continue;
      on_line(pending.substr(start, i - start));
      start = i + 1;
    }
    pending.erase(0, start);
  };
}

}  // namespace fabrica
