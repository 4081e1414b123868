// SPDX-License-Identifier: BSD-3-Clause
#include "model_file.h"

#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <stdlib.h>
#include <unistd.h>
#include <visp3/mbt/vpMbGenericTracker.h>

#include "mbfuse/model_import/import_building.h"
#include "vrml_check.h"

namespace mbfuse {
namespace internal {
namespace {

// Points std::cout at another buffer for its lifetime and restores it however the scope ends.
class CoutRedirect {
 public:
  explicit CoutRedirect(std::streambuf* target) : previous_(std::cout.rdbuf(target)) {}
  ~CoutRedirect() { std::cout.rdbuf(previous_); }
  CoutRedirect(const CoutRedirect&) = delete;
  CoutRedirect& operator=(const CoutRedirect&) = delete;

 private:
  std::streambuf* previous_;
};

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
  // ViSP's .cao parser prints "> N points" and so on to std::cout even when not verbose; keep
  // our tools' output clean. std::cout is process-wide, so it is silenced only while the model
  // loads and restored on every way out of that scope, exceptions included.
  std::ostringstream parser_chatter;
  const CoutRedirect silence(parser_chatter.rdbuf());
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
