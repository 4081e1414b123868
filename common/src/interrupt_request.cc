// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/common/interrupt_request.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include <pthread.h>
#include <sys/signalfd.h>
#include <unistd.h>

namespace mbfuse {

InterruptRequest::InterruptRequest() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  if (pthread_sigmask(SIG_BLOCK, &signals, &previous_) != 0)
    throw std::runtime_error("InterruptRequest: cannot block SIGINT and SIGTERM");
  fd_ = signalfd(-1, &signals, SFD_NONBLOCK | SFD_CLOEXEC);
  if (fd_ < 0) {
    const std::string why = std::strerror(errno);
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
    throw std::runtime_error("InterruptRequest: no signalfd: " + why);
  }
}

InterruptRequest::~InterruptRequest() {
  if (signal_ == 0)
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  ::close(fd_);
}

bool InterruptRequest::Requested() {
  if (signal_ != 0)
    return true;
  signalfd_siginfo info{};
  if (::read(fd_, &info, sizeof(info)) != static_cast<ssize_t>(sizeof(info)))
    return false;  // EAGAIN: none pending.
  signal_ = static_cast<int>(info.ssi_signo);
  // A second signal ends the process as it would have without this object.
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  return true;
}

}  // namespace mbfuse
