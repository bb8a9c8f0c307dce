#pragma once
// Interruptions end the process cleanly: no hidden temporary left beside an output, and no child
// (POV-Ray, Blender) left running after Fabrica has gone.

#include <sys/types.h>
#include <filesystem>

namespace fabrica {

// Makes SIGINT, SIGTERM and SIGHUP end the process cleanly; called by main() before any other
// thread starts. The signals are blocked in every thread, and one thread waits for them. On
// one, it removes the temporaries still registered, sends SIGTERM to the children still
// registered (SIGKILL to those still running 2 s later), writes "fabrica: interrupted
// (SIGTERM)" to stderr and exits with 128 + the signal's number. Without it (the tests'
// programs), the registrations below cost a lock and nothing else.
void handle_interruptions();

// Returns at once, unless an interruption is being handled: then it waits for the handling
// thread to end the process, so that the main thread, whose work the interruption cut short
// (a child killed, a file removed), neither reports that as an error nor exits first.
void wait_if_interrupted();

// The signal mask the process had before handle_interruptions() blocked the three signals: a
// child must start with it, or it could not be interrupted.
const sigset_t& child_signal_mask();

// A temporary file or folder (removed whole) while the object lives.
class RegisteredTemporary {
 public:
  explicit RegisteredTemporary(std::filesystem::path path);
  ~RegisteredTemporary();
  RegisteredTemporary(const RegisteredTemporary&) = delete;
  RegisteredTemporary& operator=(const RegisteredTemporary&) = delete;

 private:
  std::filesystem::path path_;
};

// While one lives, an output is being moved into place (AtomicFile's and AtomicFolder's
// commit()): an interruption waits for it to end (10 s at most) before it removes anything, and
// once an interruption has begun, none starts.
class CommitSection {
 public:
  CommitSection();
  ~CommitSection();
  CommitSection(const CommitSection&) = delete;
  CommitSection& operator=(const CommitSection&) = delete;
};

// A child process, while the object lives.
class RegisteredChild {
 public:
  explicit RegisteredChild(pid_t pid);
  ~RegisteredChild();
  RegisteredChild(const RegisteredChild&) = delete;
  RegisteredChild& operator=(const RegisteredChild&) = delete;

 private:
  pid_t pid_;
};

}  // namespace fabrica
