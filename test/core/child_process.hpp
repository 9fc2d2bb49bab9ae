#pragma once
/// @file child_process.hpp
/// A program run as a child process by the tests (deploy_sim, deployment_node): started with its
/// output in a log file, waited for with a timeout that fails instead of hanging.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace idp_test {

/// waitChild()'s answer for a child it had to kill.
constexpr int kChildTimedOut = -1000;

/// Starts `program` (its own argv[0]) with `args`, stdout and stderr into `log`; returns the pid.
inline pid_t startChild(const std::string& program, const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    FILE* out = std::freopen(log.c_str(), "w", stdout);
    (void)out;
    ::dup2(::fileno(stdout), 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    std::_Exit(127);
  }
  return pid;
}

/// Waits up to `timeout_s` of wall time for the child: its exit code, or -signal if a signal ended
/// it (*signalled true); past the timeout it is killed (SIGKILL) and kChildTimedOut returned.
inline int waitChild(pid_t pid, double timeout_s, bool* signalled = nullptr) {
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 || std::chrono::steady_clock::now() > deadline) {
      if (r >= 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
      }
      return kChildTimedOut;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (signalled) *signalled = WIFSIGNALED(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

}  // namespace idp_test
