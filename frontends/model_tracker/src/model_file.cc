// SPDX-License-Identifier: BSD-3-Clause
#include "model_file.h"

#include <filesystem>
#include <stdexcept>

#include <stdlib.h>
#include <unistd.h>
#include <visp3/mbt/vpMbGenericTracker.h>

#include "mbfuse/model_import/import_building.h"
#include "vrml_check.h"

namespace mbfuse {
namespace internal {
namespace {

/// A .cao of the model in the temporary directory for ViSP's loader, removed when done.
class TemporaryCao {
 public:
  explicit TemporaryCao(const PolygonModel& model) {
    std::string name =
        (std::filesystem::temp_directory_path() / "mbfuse-model-XXXXXX.cao").string();
    const int fd = mkstemps(name.data(), 4);
    if (fd < 0)
      throw std::runtime_error("cannot create a temporary file for the model: " + name);
    close(fd);
    path_ = name;
    WriteCao(path_, model);
  }
  ~TemporaryCao() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TemporaryCao(const TemporaryCao&) = delete;
  TemporaryCao& operator=(const TemporaryCao&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

std::optional<PolygonModel> ReadTrackerModel(const std::string& path) {
  if (IsPolygonModelFile(path))
    return ReadPolygonModel(path);
  CheckVrmlReadable(path);
  return std::nullopt;
}

namespace {

void LoadCao(const std::string& cao, const std::string& named, vpMbGenericTracker* tracker) {
  // ViSP 3.5's .cao parser prints six "> N points" lines per tracker to std::cout whatever its
  // verbose flag, and nothing in its interface turns that off. They are left alone: std::cout
  // belongs to the whole process, and pointing it elsewhere while a model loads would swallow
  // what the caller's other threads write meanwhile.
  std::unique_lock<std::mutex> coin;
  if (!IsCaoFile(cao))
    coin = LockCoin();  // A .wrl: ViSP reads it with Coin.
  try {
    tracker->loadModel(cao);
  } catch (const vpException& e) {
    throw std::runtime_error(named + ": ViSP cannot load the model: " + e.getStringMessage());
  }
}

}  // namespace

void LoadModelFile(const std::string& path,
                   const std::optional<PolygonModel>& model,
                   vpMbGenericTracker* tracker) {
  std::optional<TemporaryCao> imported;
  if (model && !IsCaoFile(path))
    imported.emplace(*model);
  LoadCao(imported ? imported->path() : path, path, tracker);
}

void LoadModel(const PolygonModel& model, vpMbGenericTracker* tracker) {
  const TemporaryCao part(model);
  LoadCao(part.path(), "the model near the camera", tracker);
}

}  // namespace internal
}  // namespace mbfuse
