// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/sequence_source.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <stdlib.h>
#include <unistd.h>

#include "mbfuse/io/lens_undistortion.h"
#include "mbfuse/io/tum_sequence.h"
#include "mbfuse/io/visp_castle_sequence.h"
#include "mbfuse/io/visp_rgbd_sequence.h"
#ifdef MBFUSE_HAVE_OPENNI2
#include "mbfuse/io/openni2_source.h"
#endif

namespace mbfuse {
namespace fs = std::filesystem;
namespace {

constexpr const char* kDevicePrefix = "openni2://";

std::unique_ptr<FrameSource> OpenNI2(const std::string& uri) {
#ifdef MBFUSE_HAVE_OPENNI2
  OpenNI2Options options;
  options.uri = uri;
  return std::make_unique<OpenNI2Source>(options);
#else
  throw std::runtime_error((uri.empty() ? std::string(kDevicePrefix) : uri) +
                           ": this build has no OpenNI2 support (libopenni2-dev was not found)");
#endif
}

bool IsCastleSimu(const fs::path& p) {
  return fs::is_directory(p / "Images") && fs::is_directory(p / "CameraPose") &&
         fs::exists(p / "Config/chateau.xml");
}

/// Castle-simu's scene as ViSP's own test tracks it: the castle and the ViSP-logo cube beside it,
/// which the images show (Models/chateau.cao alone leaves it out, and to a run it is clutter:
/// smoothing 2.2 mm against 0.86 mm with it, benchmarks/README.md). A .cao of two load lines,
/// placed as ViSP's test places the cube (T = [[-1,0,0,-0.2],[0,0,1,0.12],[0,1,0,-0.15]]: a half
/// turn about (0,1,1)), written once per dataset folder to the temporary directory; a file,
/// because every reader of a model (ViSP's, ours) takes one.
std::string CastleSimuModel(const fs::path& root) {
  const std::string models = fs::absolute(root / "Models").lexically_normal().string();
  if (models.find_first_of("\",)") != std::string::npos || !fs::exists(root / "Models/cube.cao"))
    return models + "/chateau.cao";  // No cube, or a path that a load line could not name.
  const double half_turn = M_PI / std::sqrt(2.0);
  std::ostringstream text;
  text << std::setprecision(17) << "V1\n# Castle-simu as ViSP's own test tracks it (mbfuse)\n"
       << "load(\"" << models << "/chateau.cao\")\n"
       << "load(\"" << models << "/cube.cao\", t=[-0.2;0.12;-0.15], tu=[0;" << half_turn << ";"
       << half_turn << "])\n0\n0\n0\n0\n0\n0\n";
  const fs::path path =
      fs::temp_directory_path() /
      ("mbfuse-castle-simu-v1-" + std::to_string(std::hash<std::string>{}(models)) + ".cao");
  if (fs::exists(path))
    return path.string();
  // Written beside and renamed into place: another process reading it sees all of it or none.
  std::string scratch = path.string() + ".XXXXXX";
  const int fd = mkstemp(scratch.data());
  if (fd < 0)
    throw std::runtime_error("cannot write Castle-simu's model to " + path.string());
  close(fd);
  std::ofstream file(scratch);
  file << text.str();
  file.close();
  std::error_code failed;
  if (file.good())
    fs::rename(scratch, path, failed);
  if (!file.good() || failed) {
    fs::remove(scratch, failed);
    throw std::runtime_error("cannot write Castle-simu's model to " + path.string());
  }
  return path.string();
}

/// ViSP's grey image sequences for model-based tracking (mbt/cube): <folder>/image%04d.pgm, with
/// <folder's name>.cao and .xml beside the folder.
fs::path VispImagesModel(const fs::path& p) {
  const fs::path normal = p.lexically_normal();
  const std::string name = normal.filename().empty() ? normal.parent_path().filename().string()
                                                     : normal.filename().string();
  const fs::path parent = fs::absolute(normal).parent_path();
  const fs::path model =
      (normal.filename().empty() ? parent.parent_path() : parent) / (name + ".cao");
  if (fs::exists(p / "image0000.pgm") && fs::exists(model) &&
      fs::exists(fs::path(model).replace_extension(".xml")))
    return model;
  return {};
}

}  // namespace

const char* SequenceKinds() {
  return "a TUM RGB-D folder (rgb.txt, depth.txt), ViSP's Castle-simu folder (Images/, Depth/, "
         "CameraPose/), ViSP's RGB-D recording layout (mbt-depth/castel: depth_M_color.txt, "
         "<name>.cao/.xml, image_%04d + depth_image_%04d.bin), ViSP's grey image folders "
         "(mbt/cube: "
         "image%04d.pgm, with cube.cao and cube.xml beside the folder), an OpenNI2 recording "
         "(.oni), or openni2:// for a live device";
}

std::string SequenceName(const std::string& path) {
  if (path.rfind(kDevicePrefix, 0) == 0)
    return "openni2";
  const fs::path normal = fs::path(path).lexically_normal();
  return normal.filename().empty() ? normal.parent_path().filename().string()
                                   : normal.filename().string();
}

std::string DefaultModelPath(const std::string& path) {
  const fs::path p(path);
  if (path.rfind(kDevicePrefix, 0) == 0 || p.extension() == ".oni")
    return "";
  if (IsCastleSimu(p))
    return CastleSimuModel(p);
  if (VispRgbdSequence::Holds(path))
    return VispRgbdSequence::ModelOf(path);
  if (!VispImagesModel(p).empty())
    return VispImagesModel(p).string();
  return (p / "model/building.cao").string();
}

namespace {

OpenedSequence OpenSequenceAsRecorded(const std::string& path) {
  OpenedSequence out;
  if (path.rfind(kDevicePrefix, 0) == 0) {
    out.kind = "openni2";
    out.name = SequenceName(path);
    out.source = OpenNI2(path.substr(std::string(kDevicePrefix).size()));
    return out;
  }
  const fs::path p(path);
  out.name = SequenceName(path);
  if (p.extension() == ".oni") {
    if (!fs::is_regular_file(p))
      throw std::runtime_error(path + ": no such OpenNI2 recording");
    out.kind = "oni";
    out.source = OpenNI2(path);
    return out;
  }
  if (!fs::is_directory(p))
    throw std::runtime_error(path + ": no such folder (expected " + SequenceKinds() + ")");
  if (fs::exists(p / "rgb.txt") || fs::exists(p / "depth.txt")) {
    out.kind = "tum";
    out.source = std::make_unique<TumSequence>(path);
    out.default_model = DefaultModelPath(path);
    return out;
  }
  if (IsCastleSimu(p)) {
    out.kind = "visp_castle";
    out.source = std::make_unique<VispCastleSequence>(path);
    out.default_model = DefaultModelPath(path);
    return out;
  }
  if (VispRgbdSequence::Holds(path)) {
    out.kind = "visp_rgbd";
    out.source = std::make_unique<VispRgbdSequence>(path);
    out.default_model = DefaultModelPath(path);
    return out;
  }
  if (const fs::path model = VispImagesModel(p); !model.empty()) {
    out.kind = "visp_images";
    out.source = std::make_unique<VispImageSequence>(
        (p / "image%04d.pgm").string(), 0, fs::path(model).replace_extension(".xml").string());
    out.default_model = model.string();
    return out;
  }
  throw std::runtime_error(path + ": not a sequence: expected " + std::string(SequenceKinds()));
}

}  // namespace

OpenedSequence OpenSequence(const std::string& path) {
  OpenedSequence out = OpenSequenceAsRecorded(path);
  out.source = WithoutLensDistortion(std::move(out.source));
  return out;
}

}  // namespace mbfuse
