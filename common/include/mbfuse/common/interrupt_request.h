// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <csignal>

namespace mbfuse {

/// Ctrl-C (SIGINT) and SIGTERM as a request to stop at a point of the caller's choosing (a run
/// stops before its next frame and writes what it has), instead of the process dying at once.
///
/// It holds no global state: the signals are blocked in the calling thread, and so in every
/// thread started after it, and read from a signalfd when Requested() is asked. Construct it first
/// in main(), before any thread starts (a thread started earlier would still take the signal and
/// end the process). After the first request the calling thread takes the signals as before, so a
/// second Ctrl-C ends a run that does not stop.
class InterruptRequest {
 public:
  InterruptRequest();
  ~InterruptRequest();
  InterruptRequest(const InterruptRequest&) = delete;
  InterruptRequest& operator=(const InterruptRequest&) = delete;

  /// Whether SIGINT or SIGTERM has come (never blocks).
  bool Requested();
  /// The exit status a shell gives a process ended by that signal (130 for SIGINT, 143 for
  /// SIGTERM); 0 while none has come.
  int ExitStatus() const { return signal_ == 0 ? 0 : 128 + signal_; }

 private:
  int fd_ = -1;
  sigset_t previous_{};
  int signal_ = 0;
};

}  // namespace mbfuse
