// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// What every harness shares. The readers take paths, as users give them, so each input is
// written to a scratch file first; and a reader may refuse an input only the documented way.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace mbfuse::fuzz {

/// A file holding one input, in a folder of this process's own; removed again on destruction.
class ScratchFile {
 public:
  /// `name` keeps the extension the reader dispatches on (e.g. "input.ply").
  ScratchFile(const std::string& name, const uint8_t* data, size_t size);
  ~ScratchFile();
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

[[noreturn]] void ReportUncleanError(const std::string& path, const char* kind, const char* what);

/// Runs `read`. Returning, or throwing std::runtime_error / std::invalid_argument whose message
/// names the file, is a clean refusal. Any other exception (std::bad_alloc, std::length_error, an
/// SDK's own type, or an error that does not say which file) aborts, so the fuzzer reports it.
template <typename Read>
void ExpectCleanRefusal(const std::string& path, Read&& read) {
  try {
    read();
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(path) == std::string::npos)
      ReportUncleanError(path, "runtime_error without the file's name", e.what());
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).find(path) == std::string::npos)
      ReportUncleanError(path, "invalid_argument without the file's name", e.what());
  } catch (const std::exception& e) {
    ReportUncleanError(path, "unexpected exception type", e.what());
  }
}

}  // namespace mbfuse::fuzz
