// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/pipeline/motion_prior.h"

#include <cmath>
#include <stdexcept>

namespace mbfuse {

MotionPrior::MotionPrior(const MotionPriorOptions& options) : options_(options) {
  if (!(options.sigma_m_per_s > 0.0) || !(options.sigma_rad_per_s > 0.0) ||
      !(options.baseline_s > 0.0) ||
      !std::isfinite(options.sigma_m_per_s + options.sigma_rad_per_s))
    throw std::invalid_argument("MotionPriorOptions: the sigmas and the baseline must be > 0");
}

void MotionPrior::Observe(const PoseEstimate& estimate) {
  gap_steps_ = 0;
  if (!recent_.empty() && recent_.back().t_ns >= estimate.t_ns)
    recent_.clear();  // Time went back: the fuser restarted.
  recent_.push_back(estimate);
  while (recent_.size() > 2 && (estimate.t_ns - recent_[1].t_ns) * 1e-9 >= options_.baseline_s)
    recent_.pop_front();
}

void MotionPrior::Reset() {
  recent_.clear();
  gap_steps_ = 0;
}

Vector6d MotionPrior::Velocity() const {
  if (recent_.size() < 2)
    return Vector6d::Zero();
  const PoseEstimate& first = recent_.front();
  const PoseEstimate& last = recent_.back();
  const double dt = (last.t_ns - first.t_ns) * 1e-9;
  // The mean velocity over the baseline in the latest camera frame (not the first's: through a
  // turn that would point the extrapolation off by half the turn), and the mean turn rate.
  Vector6d velocity;
  velocity << last.T_M_C.rotation().inverse() *
                  (last.T_M_C.translation() - first.T_M_C.translation()),
      LogSO3<double>(first.T_M_C.rotation().inverse() * last.T_M_C.rotation());
  return velocity / dt;
}

RelativePose MotionPrior::Step(const PoseEstimate& from, int64_t t_to_ns) {
  if (t_to_ns <= from.t_ns)
    throw std::invalid_argument("MotionPrior::Step: t_to_ns must be after the state's stamp");
  const double dt = (t_to_ns - from.t_ns) * 1e-9;
  RelativePose step;
  step.t_from_ns = from.t_ns;
  step.t_to_ns = t_to_ns;
  step.T_from_to = PosePlus(Pose3::Identity(), Vector6d(Velocity() * dt));
  const double growth = 2.0 * ++gap_steps_ - 1.0;
  const double p = std::pow(options_.sigma_m_per_s * dt, 2) * growth;
  const double r = std::pow(options_.sigma_rad_per_s * dt, 2) * growth;
  step.covariance = Matrix6d::Zero();
  step.covariance.diagonal() << p, p, p, r, r, r;
  return step;
}

}  // namespace mbfuse
