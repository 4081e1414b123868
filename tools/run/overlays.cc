// SPDX-License-Identifier: BSD-3-Clause
#include "overlays.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mbfuse/model/model_projection.h"

namespace mbfuse {

OverlayWriter::OverlayWriter(
    std::string out, int every, std::string video, const PolygonModel& model, FusionMode mode)
    : out_(std::move(out)), every_(every), video_(std::move(video)), model_(model), mode_(mode) {
  if (every_ > 0)
    std::filesystem::create_directories(out_ + "/overlays");
}

cv::Mat OverlayWriter::Draw(const RgbdFrame& frame, const PipelineFrame& f) const {
  cv::Mat image = frame.bgr.clone();
  if (f.estimate) {
    // The colour says which measurement held the pose (BGR).
    const std::string held = f.HeldBy();
    const cv::Scalar color = held == "tracker"    ? cv::Scalar(0, 220, 0)
                             : held == "depth"    ? cv::Scalar(255, 200, 0)
                             : held == "odometry" ? cv::Scalar(0, 140, 255)
                                                  : cv::Scalar(200, 0, 255);
    for (const auto& e : VisibleEdges(model_, frame.camera, 0.1, f.estimate->T_M_C)) {
      cv::line(image,
               cv::Point2d(e.a_px.x(), e.a_px.y()),
               cv::Point2d(e.b_px.x(), e.b_px.y()),
               color,
               2,
               cv::LINE_AA);
    }
  }
  const std::string label =
      std::string(ToString(mode_)) +
      (f.estimate ? std::string("  held by ") + f.HeldBy() : "  (no pose)") +
      (f.tracked ? std::string("  tracker: ") + ToString(f.track.status) : "") +
      (f.alignment ? "  depth rank " + std::to_string(f.alignment->rank) : "");
  cv::putText(image,
              label,
              cv::Point(10, 25),
              cv::FONT_HERSHEY_SIMPLEX,
              0.45,
              cv::Scalar(255, 255, 255),
              2);
  // Where the run stands: tracking, searching, ambiguous (n hypotheses), relocalised.
  std::string where = ToString(f.localization);
  if (f.localization == LocalizationStatus::kAmbiguous)
    where += " (" + std::to_string(f.hypotheses) + " hypotheses)";
  if (f.kidnapped)
    where += " after a kidnap: the window restarted";
  cv::putText(image,
              where,
              cv::Point(10, 48),
              cv::FONT_HERSHEY_SIMPLEX,
              0.5,
              f.localization == LocalizationStatus::kTracking ? cv::Scalar(0, 220, 0)
                                                              : cv::Scalar(0, 200, 255),
              2);
  return image;
}

void OverlayWriter::Add(const RgbdFrame& frame, const PipelineFrame& f) {
  const bool write_png = every_ > 0 && index_ % every_ == 0;
  ++index_;
  if (!write_png && video_.empty())
    return;
  const cv::Mat image = Draw(frame, f);
  if (write_png) {
    char name[64];
    std::snprintf(name, sizeof(name), "/overlays/%06d.png", index_ - 1);
    cv::imwrite(out_ + name, image);
    written_.emplace_back(frame.t_ns, std::string("..") + name);
  }
  if (!video_.empty()) {
    if (!writer_.isOpened() &&
        !writer_.open(video_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, image.size())) {
      throw std::runtime_error(video_ + ": cannot write the video");
    }
    writer_.write(image);
  }
}

}  // namespace mbfuse
