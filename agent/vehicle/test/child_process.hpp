#pragma once
// A program the test starts (Debian's gpsfake, socat) and stops at the end
// of its scope: SIGTERM, then waited for.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <string>
#include <vector>

extern char** environ;

namespace auvmap::agent::vehicle::testing_child {

struct ChildProcess {
  /// Starts args[0] (looked up on PATH) with args; pid <= 0 when it cannot.
  explicit ChildProcess(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid = -1;
  }
  ~ChildProcess() {
    if (pid <= 0) return;
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  pid_t pid = -1;
};

}  // namespace auvmap::agent::vehicle::testing_child
