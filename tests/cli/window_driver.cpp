// Drives `fabrica view` with a real mouse, for ViewCli's drag test, under xvfb-run (which gives
// this program and its children the display): starts the window with a screenshot after it
// settles, waits for it to show, drags in the picture with xdotool (left button: orbit), and
// exits with the window's status, its output passed through. Run Xvfb with -noreset: each
// xdotool call is a client that comes and goes, and a server that resets as its last client
// leaves refuses the window that connects just then.
//
// usage: window_driver FABRICA SCENE SHOT.png [fabrica view options...]
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

pid_t spawn(const std::vector<std::string>& args, int out_fd = -1) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (out_fd >= 0) posix_spawn_file_actions_adddup2(&actions, out_fd, 1);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int e = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return e == 0 ? pid : -1;
}

int wait_for(pid_t pid) {
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// xdotool with these arguments; its standard output.
std::string xdotool(std::vector<std::string> args) {
  args.insert(args.begin(), "xdotool");
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = spawn(args, fds[1]);
  ::close(fds[1]);
  if (pid < 0) {
    std::fprintf(stderr, "window_driver: cannot run xdotool (Debian's xdotool package)\n");
    std::exit(3);
  }
  std::string out;
  char buf[256];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, std::size_t(n));
  ::close(fds[0]);
  wait_for(pid);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: window_driver FABRICA SCENE SHOT.png [view options...]\n");
    return 2;
  }
  std::vector<std::string> view = {argv[1], "view", argv[2], "--screenshot", argv[3]};
  for (int a = 4; a < argc; ++a) view.emplace_back(argv[a]);
  const pid_t window = spawn(view);
  if (window < 0) {
    std::fprintf(stderr, "window_driver: cannot start %s\n", argv[1]);
    return 3;
  }
  // The window, once it shows (its title is "Fabrica - SCENE").
  std::string id;
  const auto start = std::chrono::steady_clock::now();
  while (id.empty() && std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    int status = 0;
    if (::waitpid(window, &status, WNOHANG) == window)  // it ended before showing
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    id = xdotool({"search", "--onlyvisible", "--name", "^Fabrica - "});
    if (id.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  id = id.substr(0, id.find('\n'));
  if (id.empty()) {
    std::fprintf(stderr, "window_driver: no window showed in 60 s\n");
    ::kill(window, SIGTERM);
    wait_for(window);
    return 3;
  }
  // A drag right of the panel: press, 40 moves of (4, 1) pixels 30 ms apart, release. Dear
  // ImGui 1.86 sees the buttons as they are when a frame starts, so a press, the moves and the
  // release all within one frame would be no drag: the window shows only once its first frame's
  // disks are drawn (the slow one, compiling the shaders), and the drag takes longer than a
  // slow frame.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  xdotool({"mousemove", "--window", id, "650", "350"});
  xdotool({"mousedown", "1"});
  for (int k = 0; k < 40; ++k) {
    xdotool({"mousemove_relative", "--", "4", "1"});
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  xdotool({"mouseup", "1"});
  // Its screenshot, within two minutes.
  const auto released = std::chrono::steady_clock::now();
  for (;;) {
    int status = 0;
    if (::waitpid(window, &status, WNOHANG) == window)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (std::chrono::steady_clock::now() - released > std::chrono::minutes(2)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::fprintf(stderr, "window_driver: the window took its screenshot not within 2 minutes\n");
  ::kill(window, SIGTERM);
  wait_for(window);
  return 3;
}
