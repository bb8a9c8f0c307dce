#include "fabrica/illustrate/interrupt.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace fabrica {
namespace fs = std::filesystem;

namespace {

struct Registry {
  std::mutex mutex;
  std::multiset<fs::path> temporaries;
  std::multiset<pid_t> children;
  bool ending = false;  // set by the signal thread: nothing is registered or removed after it
  int committing = 0;   // CommitSections under way, which the signal thread lets finish
  std::condition_variable committed;
  int stderr_fd = 2;  // a copy of stderr as it was: a reader may have pointed fd 2 elsewhere
};

Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: the signal thread may outlive main()
  return *r;
}

sigset_t& saved_mask() {
  static sigset_t mask = [] {
    sigset_t m;
    sigemptyset(&m);
    pthread_sigmask(SIG_BLOCK, nullptr, &m);
    return m;
  }();
  return mask;
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "a signal";
  }
}

[[noreturn]] void end_on(int sig) {
  Registry& r = registry();
  std::vector<fs::path> temporaries;
  std::vector<pid_t> children;
  {
    std::unique_lock<std::mutex> lock(r.mutex);
    r.ending = true;
    // An output being moved into place is finished first (renames: quick), so that a folder
    // never holds half of one run's files and half of another's.
    r.committed.wait_for(lock, std::chrono::seconds(10), [&] { return r.committing == 0; });
    temporaries.assign(r.temporaries.begin(), r.temporaries.end());
    children.assign(r.children.begin(), r.children.end());
  }
  for (pid_t pid : children) ::kill(pid, SIGTERM);
  // Each child reaped here or by the thread waiting for it (then waitpid says ECHILD).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  for (pid_t pid : children) {
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  for (const fs::path& p : temporaries) {
    std::error_code ec;
    fs::remove_all(p, ec);
  }
  const std::string line = std::string("fabrica: interrupted (") + signal_name(sig) + ")\n";
  [[maybe_unused]] const ssize_t n = ::write(r.stderr_fd, line.data(), line.size());
  ::_exit(128 + sig);
}

}  // namespace

void handle_interruptions() {
  sigset_t mask;
  sigemptyset(&mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&mask, sig);
  saved_mask();  // before blocking
  // ITK's readers are quietened by pointing fd 2 at /dev/null for a while (QuietStderr).
  if (const int fd = ::fcntl(2, F_DUPFD_CLOEXEC, 3); fd >= 0) registry().stderr_fd = fd;
  pthread_sigmask(SIG_BLOCK, &mask, nullptr);
  std::thread([mask] {
    int sig = 0;
    while (sigwait(&mask, &sig) != 0) {
    }
    end_on(sig);
  }).detach();
}

void wait_if_interrupted() {
  Registry& r = registry();
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    if (!r.ending) return;
  }
  for (;;) ::pause();  // the handling thread calls _exit()
}

const sigset_t& child_signal_mask() { return saved_mask(); }

CommitSection::CommitSection() {
  Registry& r = registry();
  std::unique_lock<std::mutex> lock(r.mutex);
  // After an interruption no output is moved into place: wait for the end.
  while (r.ending) r.committed.wait(lock);
  ++r.committing;
}

CommitSection::~CommitSection() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  --r.committing;
  r.committed.notify_all();
}

RegisteredTemporary::RegisteredTemporary(fs::path path) : path_(std::move(path)) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.ending) r.temporaries.insert(path_);
}

RegisteredTemporary::~RegisteredTemporary() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (auto it = r.temporaries.find(path_); it != r.temporaries.end()) r.temporaries.erase(it);
}

RegisteredChild::RegisteredChild(pid_t pid) : pid_(pid) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.ending) r.children.insert(pid_);
}

RegisteredChild::~RegisteredChild() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (auto it = r.children.find(pid_); it != r.children.end()) r.children.erase(it);
}

}  // namespace fabrica
