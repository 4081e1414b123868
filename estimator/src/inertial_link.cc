// SPDX-License-Identifier: BSD-3-Clause
#include "inertial_link.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "mbfuse/factors/imu_factor.h"
#include "mbfuse/factors/motion_state_factors.h"
#include "smoother_blocks.h"

namespace mbfuse::internal {

using smoother_blocks::BlockOf;
using smoother_blocks::kStateTangentSize;
using smoother_blocks::MotionSigmas;
using smoother_blocks::MotionSqrtInformation;
using smoother_blocks::PoseOf;
using smoother_blocks::VectorOf;

void KeepImuReading(const ImuSample& sample,
                    int64_t keep_from_ns,
                    std::vector<ImuSample>* readings) {
  const auto first_after = std::upper_bound(
      readings->begin(), readings->end(), keep_from_ns, [](int64_t t, const ImuSample& reading) {
        return t < reading.t_ns;
      });
  if (first_after - readings->begin() > 1) {
    readings->erase(readings->begin(), first_after - 1);
  }
  readings->push_back(sample);
}

void PredictThroughImu(const ImuPreintegration& preintegration,
                       const ImuOptions& imu,
                       const Pose3& T_M_C_from,
                       const Vector9d& motion_from,
                       Pose3* T_M_C_to,
                       Vector9d* motion_to) {
  const Eigen::Vector3d gravity(0.0, 0.0, -imu.gravity_mps2);
  Pose3 T_M_Ij;
  Eigen::Vector3d v_j;
  preintegration.Predict(T_M_C_from * imu.T_C_I, motion_from.head<3>(), gravity, &T_M_Ij, &v_j);
  *T_M_C_to = T_M_Ij * imu.T_C_I.Inverse();
  T_M_C_to->Normalize();
  *motion_to = motion_from;
  motion_to->head<3>() = v_j;
}

InertialLink LinkThroughImu(const std::vector<ImuSample>& readings,
                            const ImuOptions& imu,
                            int64_t t_from_ns,
                            const Pose3& T_M_C_from,
                            const Vector9d& motion_from,
                            int64_t t_to_ns) {
  const double dt = static_cast<double>(t_to_ns - t_from_ns) * 1e-9;
  InertialLink link;
  link.T_M_C_to = T_M_C_from;
  link.motion_to = motion_from;
  if (!ImuCovers(readings, t_from_ns, t_to_ns, static_cast<int64_t>(imu.max_gap_s * 1e9))) {
    link.cost = MotionStateChangeFactor::Create(
        MotionSqrtInformation(MotionSigmas(imu.velocity_change_sigma_mps,
                                           imu.noise.gyro_random_walk * std::sqrt(dt),
                                           imu.noise.accel_random_walk * std::sqrt(dt))));
    return link;
  }
  link.preintegration = PreintegrateBetween(
      readings, t_from_ns, t_to_ns, motion_from.segment<3>(3), motion_from.tail<3>(), imu.noise);
  PredictThroughImu(
      *link.preintegration, imu, T_M_C_from, motion_from, &link.T_M_C_to, &link.motion_to);
  link.cost = ImuFactor::Create(
      *link.preintegration, imu.T_C_I, Eigen::Vector3d(0.0, 0.0, -imu.gravity_mps2));
  return link;
}

std::optional<LinkedState> FuseThroughLinks(const std::vector<ResidualTerm>& terms,
                                            const PoseBlock& x_from,
                                            const MotionBlock& motion_from,
                                            const Eigen::MatrixXd& P_from,
                                            const PoseBlock& x_to,
                                            const MotionBlock& motion_to,
                                            bool with_pair_covariance) {
  const std::optional<Linearization> linearization =
      Linearize(terms, {x_from, x_to}, {motion_from, motion_to});
  if (!linearization) {
    return std::nullopt;
  }
  const Eigen::MatrixXd J(linearization->J);  // Columns: pose_i, pose_j, motion_i, motion_j.
  Eigen::MatrixXd A_i(J.rows(), kStateTangentSize);
  Eigen::MatrixXd A_j(J.rows(), kStateTangentSize);
  A_i << J.middleCols(0, kPoseTangentSize), J.middleCols(2 * kPoseTangentSize, kMotionSize);
  A_j << J.middleCols(kPoseTangentSize, kPoseTangentSize),
      J.middleCols(2 * kPoseTangentSize + kMotionSize, kMotionSize);
  const Eigen::MatrixXd innovation =
      A_i * P_from * A_i.transpose() + Eigen::MatrixXd::Identity(J.rows(), J.rows());
  const Eigen::LLT<Eigen::MatrixXd> W(innovation);
  const Eigen::MatrixXd information = A_j.transpose() * W.solve(A_j);
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (information + information.transpose()));
  if (W.info() != Eigen::Success || llt.info() != Eigen::Success) {
    return std::nullopt;
  }
  LinkedState linked;
  linked.covariance = llt.solve(Eigen::MatrixXd::Identity(kStateTangentSize, kStateTangentSize));
  const Eigen::VectorXd dx = -llt.solve(A_j.transpose() * W.solve(linearization->r));
  linked.covariance = 0.5 * (linked.covariance + linked.covariance.transpose()).eval();
  if (!linked.covariance.allFinite() || !dx.allFinite()) {
    return std::nullopt;
  }
  if (with_pair_covariance) {
    // Given the new state, `from` is its prior updated by the links (gain K), so
    // Cov(from, to) = -K A_j C and Cov(from) = P - K A_i P + K A_j C A_j^T K^T, C the new marginal.
    const Eigen::MatrixXd K = W.solve(A_i * P_from).transpose();  // P A_i^T W, W symmetric.
    const Eigen::MatrixXd KAj = K * A_j;
    const Eigen::MatrixXd KAjC = KAj * linked.covariance;
    Eigen::MatrixXd& pair =
        linked.pair_covariance.emplace(2 * kStateTangentSize, 2 * kStateTangentSize);
    pair.topLeftCorner(kStateTangentSize, kStateTangentSize) =
        P_from - K * A_i * P_from + KAjC * KAj.transpose();
    pair.topRightCorner(kStateTangentSize, kStateTangentSize) = -KAjC;
    pair.bottomLeftCorner(kStateTangentSize, kStateTangentSize) = -KAjC.transpose();
    pair.bottomRightCorner(kStateTangentSize, kStateTangentSize) = linked.covariance;
  }
  linked.T_M_C = PosePlus(PoseOf(x_to), Vector6d(dx.head<kPoseTangentSize>()));
  linked.T_M_C.Normalize();
  linked.motion = VectorOf(motion_to) + dx.tail<kMotionSize>();
  return linked;
}

}  // namespace mbfuse::internal
