// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

namespace mbfuse {

/// A TCP port nothing listens on now (the kernel's pick), e.g. for a test's own ROS master.
inline int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    throw std::runtime_error("FreePort: no socket");
  }
  const int port = ntohs(address.sin_port);
  ::close(fd);
  return port;
}

/// A child process (a tool under test, a ROS master, rosbag play) with its output in `log`, in a
/// process group of its own; interrupted (SIGINT, as Ctrl-C), then killed if it does not end, when
/// the object goes. For tests and benchmarks that drive executables.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::string& log) {
    pid_ = ::fork();
    if (pid_ < 0)
      throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      ::setpgid(0, 0);  // Its own group, so that stopping it stops what it started.
      // A parent that blocks signals (InterruptRequest) must not pass that on to what it starts.
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      std::vector<char*> args;
      args.reserve(argv.size() + 1);
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~ChildProcess() { Stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool Running() {
    if (pid_ <= 0)
      return false;
    int status = 0;
    const pid_t done = ::waitpid(pid_, &status, WNOHANG);
    if (done == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      pid_ = -1;
      return false;
    }
    return true;
  }
  /// Waits up to `timeout` for it to end; its exit code, or -1 if it is still running.
  int Wait(std::chrono::duration<double> timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (Running()) {
      if (std::chrono::steady_clock::now() > end)
        return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return exit_code_;
  }
  /// Its process id while it runs (-1 once it has ended), e.g. for /proc/<pid>/status.
  pid_t pid() const { return pid_; }
  /// Sends `signal` to it and what it started (nothing if it has ended).
  void Signal(int signal) {
    if (Running())
      ::kill(-pid_, signal);
  }
  void Stop() {
    if (!Running())
      return;
    ::kill(-pid_, SIGINT);
    if (Wait(std::chrono::seconds(5)) == -1) {
      ::kill(-pid_, SIGKILL);
      Wait(std::chrono::seconds(5));
    }
  }

 private:
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

/// Polls `done` every 10 ms for up to `timeout`; whether it became true.
inline bool WaitFor(const std::function<bool()>& done, std::chrono::duration<double> timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace mbfuse
