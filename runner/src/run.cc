// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/run.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/io/imu_file.h"
#include "mbfuse/io/read_ahead_source.h"
#include "mbfuse/io/visp_castle_sequence.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_tracker/pose_from_points.h"
#include "mbfuse/runner/option_table.h"
#include "mbfuse/runner/report_recorder.h"
#include "mbfuse/runner/sequence_source.h"

namespace mbfuse {
namespace fs = std::filesystem;
namespace {

/// The frames of a sequence, each with the one after it when the pipeline may start on that one
/// now (Pipeline::Process's `next`). A recording is always read ahead; a live device only when
/// its next frame has already come (waiting for it would delay this frame's pose by a sensor
/// period).
class FrameFeed {
 public:
  FrameFeed(FrameSource* source, ReadAheadSource* reader, bool announce, int total)
      : source_(*source), reader_(reader), announce_(announce), total_(total) {}

  /// Frame `index`, and the time its read took.
  FrameResult Take(double* read_ms) {
    if (ahead_) {
      FrameResult read = std::move(*ahead_);
      ahead_.reset();
      *read_ms = ahead_read_ms_;
      return read;
    }
    const Stopwatch timer;
    FrameResult read = source_.Next();
    *read_ms = timer.ElapsedMs();
    return read;
  }

  /// The frame after frame `index`, read now, if the pipeline may start on it.
  const RgbdFrame* Announce(int index) {
    const bool live = source_.size() < 0;
    if (!announce_ || (total_ >= 0 && index + 1 >= total_) ||
        (live && !(reader_ && reader_->Ready())))
      return nullptr;
    const Stopwatch timer;
    ahead_ = source_.Next();
    ahead_read_ms_ = timer.ElapsedMs();
    return ahead_->status == FrameStatus::kFrame ? &ahead_->frame : nullptr;
  }

 private:
  FrameSource& source_;
  ReadAheadSource* reader_;
  bool announce_;
  int total_;
  std::optional<FrameResult> ahead_;
  double ahead_read_ms_ = 0.0;
};

}  // namespace

bool SetUpInitialization(const std::string& folder,
                         const std::string& model,
                         const RunOptions& options,
                         const FrameSource& sequence,
                         const std::vector<StampedPose>& truth,
                         Pipeline* pipeline,
                         std::string* described) {
  const fs::path beside = fs::path(model).parent_path();
  const std::string stem = fs::path(model).stem().string();
  if (options.init == InitMode::kPose) {
    // ViSP's convention: the first frame's cMo as a pose vector, <model>.0.pos.
    const std::string file = (beside / (stem + ".0.pos")).string();
    if (!fs::exists(file))
      throw std::runtime_error(file + ": no such file: --init pose needs <model>.0.pos");
    pipeline->SetInitialization(InitMode::kPose, {}, {}, ReadVispPoseFile(file).Inverse());
    *described = "pose (" + fs::path(file).filename().string() + ")";
    return true;
  }
  if (options.init == InitMode::kPoints) {
    // The model's own <model>.init (ViSP's name) with its clicks, else the generated door's.
    std::string init = (beside / (stem + ".init")).string();
    std::string clicks = (beside / (stem + ".2d.txt")).string();
    if (!fs::exists(init) || !fs::exists(clicks)) {
      init = (beside / "door.init").string();
      clicks = (beside / "door.2d.txt").string();
    }
    for (const std::string& file : {init, clicks}) {
      if (!fs::exists(file)) {
        throw std::runtime_error(file + ": no such file: --init points needs <model>.init and " +
                                 "<model>.2d.txt (or door.init and door.2d.txt) beside the model" +
                                 (truth.empty() ? " (or give --init pose with <model>.0.pos)"
                                                : " (or give --init groundtruth)"));
      }
    }
    const std::vector<Eigen::Vector3d> points = ReadVispInitFile(init);
    const std::vector<Eigen::Vector2d> pixels = ReadImagePoints(clicks);
    // The clicks describe the first image, so a set no pose fits fails on every frame: say so
    // now, before the run, rather than after it with no pose at all.
    try {
      PoseFromPoints(sequence.camera(), points, pixels);
    } catch (const std::exception& e) {
      throw std::runtime_error(init + " + " + clicks + ": " + e.what());
    }
    pipeline->SetInitialization(InitMode::kPoints, points, pixels);
    *described = fs::path(init).filename() == "door.init"
                     ? "points (model/door.init + door.2d.txt)"
                     : "points (" + fs::path(init).filename().string() + " + " +
                           fs::path(clicks).filename().string() + ")";
    return true;
  }
  if (options.init == InitMode::kAuto) {
    try {
      pipeline->SetInitialization(InitMode::kAuto);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
    *described = "auto (searched from the frames)";
    return true;
  }
  if (truth.empty())
    throw std::runtime_error(folder + ": --init groundtruth needs ground truth (groundtruth.txt)");
  *described = "first ground-truth pose";
  return false;
}

InitMode ParseInitMode(const std::string& name) {
  if (name == "points")
    return InitMode::kPoints;
  if (name == "pose")
    return InitMode::kPose;
  if (name == "groundtruth")
    return InitMode::kGroundTruth;
  if (name == "auto")
    return InitMode::kAuto;
  throw std::invalid_argument("unknown init '" + name + "' (points, pose, groundtruth, auto)");
}

ImuOptions WithImuCalibration(ImuOptions options, const ImuCalibration& calibration) {
  options.enabled = true;
  options.noise = calibration.noise;
  options.T_C_I = calibration.T_C_I;
  options.time_shift_s = calibration.time_shift_s;
  return options;
}

namespace {

constexpr int64_t kImuLeadNs = 10'000'000;  // Readings this far past a frame come before it.

struct SequenceImu {
  std::vector<ImuSample> readings;
  ImuOptions options;
};

// imu.txt and imu.yaml beside the sequence, when there and wanted; none otherwise.
SequenceImu ReadSequenceImu(const std::string& folder, const RunOptions& options) {
  SequenceImu imu;
  const fs::path readings = fs::path(folder) / "imu.txt";
  if (!options.use_imu || !fs::is_directory(folder) || !fs::exists(readings))
    return imu;
  const fs::path calibration = fs::path(folder) / "imu.yaml";
  if (!fs::exists(calibration))
    throw std::runtime_error(readings.string() +
                             " has no imu.yaml beside it (Kalibr's noise "
                             "densities, random walks and T_cam_imu; or set imu.use 0)");
  imu.options =
      WithImuCalibration(options.pipeline.fuser.imu, ReadImuCalibration(calibration.string()));
  imu.readings = ReadImuCsv(readings.string());
  return imu;
}

nlohmann::json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// report.json's "imu": what was read and fused, the latest velocity and biases, and where the
// sequence holds the simulator's true biases (imu_biases.txt), the estimate's error in sigmas.
nlohmann::json ImuReport(const std::string& folder,
                         const SequenceImu& imu,
                         const Pipeline& pipeline) {
  if (imu.readings.empty())
    return nullptr;
  nlohmann::json report = {{"readings", imu.readings.size()},
                           {"inertial_states", pipeline.inertial_states()},
                           {"steps", pipeline.diagnostics().imu_steps},
                           {"gaps", pipeline.diagnostics().imu_gaps}};
  const std::optional<MotionEstimate> motion = pipeline.LatestMotion();
  if (!motion)
    return report;
  const Eigen::Matrix<double, 9, 1> sigma = motion->covariance.diagonal().cwiseSqrt();
  report["latest_motion"] = {{"t", static_cast<double>(motion->t_ns) * 1e-9},
                             {"velocity_mps", Vector(motion->velocity_M)},
                             {"gyro_bias", Vector(motion->gyro_bias)},
                             {"accel_bias", Vector(motion->accel_bias)},
                             {"velocity_sigma", Vector(sigma.segment<3>(0))},
                             {"gyro_bias_sigma", Vector(sigma.segment<3>(3))},
                             {"accel_bias_sigma", Vector(sigma.segment<3>(6))}};
  const fs::path truth_path = fs::path(folder) / "imu_biases.txt";
  if (!fs::exists(truth_path))
    return report;
  const std::vector<ImuBiasSample> truth = ReadImuBiases(truth_path.string());
  const int64_t t_imu_ns = motion->t_ns + std::llround(imu.options.time_shift_s * 1e9);
  const auto nearest = std::min_element(
      truth.begin(), truth.end(), [&](const ImuBiasSample& a, const ImuBiasSample& b) {
        return std::abs(a.t_ns - t_imu_ns) < std::abs(b.t_ns - t_imu_ns);
      });
  report["bias_error_sigmas"] = {
      {"gyro", Vector((motion->gyro_bias - nearest->gyro).cwiseQuotient(sigma.segment<3>(3)))},
      {"accel", Vector((motion->accel_bias - nearest->accel).cwiseQuotient(sigma.segment<3>(6)))}};
  return report;
}

}  // namespace

std::string SequenceModelPath(const std::string& folder, const RunOptions& options) {
  return options.model_path.empty() ? DefaultModelPath(folder) : options.model_path;
}

RunOutput RunSequence(const std::string& folder,
                      const RunOptions& options,
                      const std::function<void(int, int)>& progress) {
  if (options.read_ahead_frames < 0)
    throw std::invalid_argument("read_ahead_frames must be >= 0 (0: no reader thread), not " +
                                std::to_string(options.read_ahead_frames));
  std::string out_of_range;
  if (!OptionsInRange(options, &out_of_range))
    throw std::invalid_argument("RunOptions: " + out_of_range);
  OpenedSequence opened = OpenSequence(folder);
  ReadAheadSource* reader = nullptr;
  if (options.read_ahead_frames > 0) {
    auto read_ahead =
        std::make_unique<ReadAheadSource>(std::move(opened.source), options.read_ahead_frames);
    reader = read_ahead.get();
    opened.source = std::move(read_ahead);
  }
  FrameSource& sequence = *opened.source;
  const std::vector<StampedPose> truth = sequence.groundtruth();
  const std::string model = SequenceModelPath(folder, options);
  if (model.empty())
    throw std::runtime_error(folder + ": a " + opened.kind + " source has no model: give --model");
  if (!fs::exists(model))
    throw std::runtime_error(model + ": no model (give --model or a model/ folder)");
  const SequenceImu imu = ReadSequenceImu(folder, options);
  PipelineOptions pipeline_options = options.pipeline;
  if (!imu.readings.empty()) {
    pipeline_options.fuser.imu = imu.options;
  }
  Pipeline pipeline(model, sequence.camera(), pipeline_options);
  std::size_t next_reading = 0;
  const int64_t imu_shift_ns = std::llround(imu.options.time_shift_s * 1e9);
  std::string init_described;
  bool initialised =
      SetUpInitialization(folder, model, options, sequence, truth, &pipeline, &init_described);

  RunOutput out;
  out.truth = truth;
  // Live devices have no length: progress counts up to max_frames, or shows frames so far.
  const int length = sequence.size();
  const int total = options.max_frames > 0
                        ? (length < 0 ? options.max_frames : std::min(options.max_frames, length))
                        : length;
  ReportRecorder recorder(options.pipeline.mode);
  FrameFeed feed(&sequence, reader, options.pipeline.concurrent, total);
  bool interrupted = false, problem_told = false;
  for (int i = 0; total < 0 || i < total; ++i) {
    if (options.stop_requested && options.stop_requested()) {
      interrupted = true;
      break;
    }
    const Stopwatch timer;
    double read_ms = 0.0;
    const FrameResult read = feed.Take(&read_ms);
    if (read.status == FrameStatus::kEnd)
      break;
    if (read.status == FrameStatus::kSkipped) {
      recorder.Skipped(read.message);
      if (progress)
        progress(i + 1, total);
      continue;
    }
    if (!initialised) {
      // --init groundtruth: the pose at the first frame that was read.
      const AssociatedPoses first =
          AssociateWithTruth({{read.frame.t_ns, Pose3(), Matrix6d::Zero()}}, truth, kTruthMatchNs);
      if (first.truth.empty())
        throw std::runtime_error(folder + ": no ground truth at the first frame");
      pipeline.SetInitialization(InitMode::kPose, {}, {}, first.truth[0].T_M_C);
      initialised = true;
    }
    const RgbdFrame* next = feed.Announce(i);
    // The readings up to a little after this frame (on the camera's clock), before the frame.
    while (next_reading < imu.readings.size() &&
           imu.readings[next_reading].t_ns - imu_shift_ns <= read.frame.t_ns + kImuLeadNs)
      pipeline.AddImu(imu.readings[next_reading++]);
    const Stopwatch process_time;
    const PipelineFrame f = pipeline.Process(read.frame, next);
    const double process_ms = process_time.ElapsedMs();
    if (!f.skipped.empty()) {  // Images that do not fit the camera: counted as a skipped frame.
      recorder.Skipped(f.skipped);
      if (progress)
        progress(i + 1, total);
      continue;
    }
    if (options.on_frame)
      options.on_frame(read.frame, f);
    recorder.Add(f, read_ms, process_ms, timer.ElapsedMs());
    if (!f.tracked && !f.track.reason.empty() && !problem_told && options.on_problem) {
      problem_told = true;
      options.on_problem("frame " + std::to_string(i) + ": " + f.track.reason);
    }
    if (f.estimate)
      out.online.push_back(ToStamped(*f.estimate));
    if (progress)
      progress(i + 1, total);
  }
  if (recorder.frames() == 0 && !interrupted)
    throw std::runtime_error(folder + ": the sequence has no frames");
  for (const PoseEstimate& e : pipeline.Trajectory()) out.trajectory.push_back(ToStamped(e));
  out.tracker_valid_ns = recorder.tracker_valid_ns();
  out.report = recorder.Report(pipeline, out.trajectory, out.online, truth);
  out.report["sequence"] = opened.name;
  out.report["source"] = opened.kind;
  out.report["init"] = init_described;
  out.report["tracker_every_n_frames"] = options.pipeline.tracker_every_n_frames;
  out.report["config"] = ConfigAsJson(options);  // Every option: the run can be repeated.
  out.report["threads"]["read_ahead_frames"] = options.read_ahead_frames;
  out.report["threads"]["concurrent"] = options.pipeline.concurrent;
  out.report["imu"] = ImuReport(folder, imu, pipeline);
  if (interrupted)
    out.report["interrupted"] = true;
  if (out.trajectory.empty())
    out.report["failure"] = recorder.WhyNoPose();
  return out;
}

}  // namespace mbfuse
