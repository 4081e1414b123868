// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <string>

#include "mbfuse/io/frame_source.h"

namespace mbfuse {

/// A sequence opened by what its path holds (docs/executables.md, "Sequences"):
///  - a TUM RGB-D folder: rgb.txt and depth.txt (mbfuse_gen's output, or a real TUM folder);
///  - ViSP's Castle-simu folder (visp-images-data: Images/, Depth/, CameraPose/, Config/);
///  - ViSP's RGB-D recording layout (mbt-depth/castel: io/visp_rgbd_sequence.h);
///  - ViSP's grey image folders for model-based tracking (mbt/cube: image%04d.pgm, with
///    <folder's name>.cao and .xml beside the folder; no depth);
///  - an OpenNI2 recording: a file ending in .oni;
///  - a live OpenNI2 device: openni2:// (the first one) or openni2://<uri>.
struct OpenedSequence {
  std::unique_ptr<FrameSource> source;
  std::string kind;  ///< "tum", "visp_castle", "visp_rgbd", "visp_images", "oni" or "openni2".
  std::string name;  ///< For reports: the folder's or file's name, or "openni2".
  std::string default_model;  ///< The wireframe it comes with; empty when it has none.
};

/// Throws std::runtime_error naming the path and what was expected when it is none of the kinds,
/// and the reader's own error (e.g. OpenNI2's "no device") when it is one but cannot open.
OpenedSequence OpenSequence(const std::string& path);

/// The wireframe a sequence comes with, from its path alone (without opening it):
/// <folder>/model/building.cao for a TUM folder; for Castle-simu its castle and the cube beside it,
/// as ViSP's own test tracks them (a .cao of two load lines, written to the temporary directory).
std::string DefaultModelPath(const std::string& path);

/// OpenedSequence::name from the path alone, without opening it.
std::string SequenceName(const std::string& path);

/// The kinds, for --help.
const char* SequenceKinds();

}  // namespace mbfuse
