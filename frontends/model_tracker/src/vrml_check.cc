// SPDX-License-Identifier: BSD-3-Clause
#include "vrml_check.h"

#include <stdexcept>

#include <Inventor/SoDB.h>
#include <Inventor/SoInput.h>
#include <Inventor/errors/SoReadError.h>
#include <Inventor/nodes/SoSeparator.h>

namespace mbfuse {
namespace {

void CollectReadError(const SoError* error, void* reasons) {
  std::string& text = *static_cast<std::string*>(reasons);
  text += (text.empty() ? "" : "; ") + std::string(error->getDebugString().getString());
}

/// Coin reports read errors through a process-wide handler (by default, printed to stderr).
/// This collects them instead while it lives and puts the previous handler back on every path.
class ReadErrorCapture {
 public:
  explicit ReadErrorCapture(std::string* reasons)
      : previous_(SoReadError::getHandlerCallback()),
        previous_data_(SoReadError::getHandlerData()) {
    SoReadError::setHandlerCallback(CollectReadError, reasons);
  }
  ~ReadErrorCapture() { SoReadError::setHandlerCallback(previous_, previous_data_); }
  ReadErrorCapture(const ReadErrorCapture&) = delete;
  ReadErrorCapture& operator=(const ReadErrorCapture&) = delete;

 private:
  SoErrorCB* previous_;
  void* previous_data_;
};

}  // namespace

std::unique_lock<std::mutex> LockCoin() {
  // One lock for a library whose state is the process's own: it guards Coin, it holds no data.
  static std::mutex coin;
  return std::unique_lock<std::mutex>(coin);
}

void CheckVrmlReadable(const std::string& path) {
  const std::unique_lock<std::mutex> lock = LockCoin();
  SoDB::init();  // Idempotent; ViSP calls it as well.
  std::string reasons;
  SoSeparator* root = nullptr;
  {
    const ReadErrorCapture capture(&reasons);
    SoInput input;
    if (!input.openFile(path.c_str()))
      throw std::runtime_error(path + ": cannot open the VRML model");
    root = SoDB::readAll(&input);
  }
  if (root == nullptr) {
    throw std::runtime_error(path + ": not a VRML model that Coin can read" +
                             (reasons.empty() ? std::string() : ": " + reasons));
  }
  root->ref();
  root->unref();  // Frees the scene: ViSP reads the file again itself.
}

}  // namespace mbfuse
