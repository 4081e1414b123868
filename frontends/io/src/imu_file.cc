// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/imu_file.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "mbfuse/common/atomic_file.h"
#include "mbfuse/geometry/yaml_file.h"

namespace mbfuse {
namespace {

[[noreturn]] void Fail(const std::string& path, int line, const std::string& why) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + why);
}

// One reading from a line; false for a blank or comment line.
bool ParseReading(const std::string& path, int line_number, std::string line, ImuSample* sample) {
  const std::size_t start = line.find_first_not_of(" \t\r");
  if (start == std::string::npos || line[start] == '#') {
    return false;
  }
  for (char& c : line) {
    c = c == ',' ? ' ' : c;
  }
  std::istringstream in(line);
  long long t_ns = 0;
  double v[6];
  if (!(in >> t_ns)) {
    Fail(path, line_number, "expected a stamp in ns, then w_x w_y w_z a_x a_y a_z");
  }
  for (double& value : v) {
    std::string token;
    char* end = nullptr;
    if (!(in >> token) || (value = std::strtod(token.c_str(), &end), *end != '\0')) {
      Fail(path, line_number, "expected 7 values: t_ns, w_x, w_y, w_z, a_x, a_y, a_z");
    }
    if (!std::isfinite(value)) {
      Fail(path, line_number, "a reading is not finite");
    }
  }
  std::string extra;
  if (in >> extra) {
    Fail(path, line_number, "more than 7 values");
  }
  sample->t_ns = t_ns;
  sample->gyro = Eigen::Vector3d(v[0], v[1], v[2]);
  sample->accel = Eigen::Vector3d(v[3], v[4], v[5]);
  return true;
}

double RequiredNumber(const YAML::Node& root, const std::string& key, const std::string& path) {
  const std::optional<double> value = root[key] ? YamlNumber(root[key]) : std::optional<double>();
  if (!value || !(*value > 0.0)) {
    throw std::runtime_error(path + ": " + key + " must be a number > 0 (Kalibr's imu.yaml)");
  }
  return *value;
}

// T_cam_imu as Kalibr writes it: four rows of four numbers.
Pose3 ReadTransform(const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence() || node.size() != 4) {
    throw std::runtime_error(path + ": T_cam_imu must be 4 rows of 4 numbers");
  }
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    if (!node[r].IsSequence() || node[r].size() != 4) {
      throw std::runtime_error(path + ": T_cam_imu must be 4 rows of 4 numbers");
    }
    for (int c = 0; c < 4; ++c) {
      const std::optional<double> value = YamlNumber(node[r][c]);
      if (!value) {
        throw std::runtime_error(path + ": T_cam_imu holds something that is not a number");
      }
      T(r, c) = *value;
    }
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0 ||
      (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw std::runtime_error(path + ": T_cam_imu is not a rigid transform");
  }
  return Pose3(T.topRightCorner<3, 1>(), Eigen::Quaterniond(R).normalized());
}

}  // namespace

std::vector<ImuSample> ReadImuCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path + ": cannot read the IMU's readings");
  }
  std::vector<ImuSample> samples;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    ImuSample sample;
    if (!ParseReading(path, line_number, line, &sample)) {
      continue;
    }
    if (!samples.empty() && sample.t_ns <= samples.back().t_ns) {
      Fail(path, line_number, "the stamp does not increase");
    }
    samples.push_back(sample);
  }
  if (samples.empty()) {
    throw std::runtime_error(path + ": no IMU reading");
  }
  return samples;
}

std::vector<ImuBiasSample> ReadImuBiases(const std::string& path) {
  std::vector<ImuBiasSample> biases;
  for (const ImuSample& sample : ReadImuCsv(path)) {  // The same layout: a stamp and 3 + 3.
    biases.push_back({sample.t_ns, sample.gyro, sample.accel});
  }
  return biases;
}

void WriteImuCsv(const std::string& path, const std::vector<ImuSample>& samples) {
  std::ostringstream out;
  out << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
         "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (const ImuSample& s : samples) {
    out << s.t_ns << ',' << s.gyro.x() << ',' << s.gyro.y() << ',' << s.gyro.z() << ','
        << s.accel.x() << ',' << s.accel.y() << ',' << s.accel.z() << '\n';
  }
  WriteFileAtomically(path, out.str());
}

ImuCalibration ReadImuCalibration(const std::string& path) {
  const YAML::Node root = ReadYamlFile(path, "an IMU calibration");
  if (!root || root.IsNull()) {
    throw std::runtime_error(path + ": empty IMU calibration");
  }
  ImuCalibration calibration;
  calibration.noise.accel_noise_density = RequiredNumber(root, "accelerometer_noise_density", path);
  calibration.noise.accel_random_walk = RequiredNumber(root, "accelerometer_random_walk", path);
  calibration.noise.gyro_noise_density = RequiredNumber(root, "gyroscope_noise_density", path);
  calibration.noise.gyro_random_walk = RequiredNumber(root, "gyroscope_random_walk", path);
  if (root["update_rate"]) {
    calibration.update_rate_hz = RequiredNumber(root, "update_rate", path);
  }
  const YAML::Node placement = root["cam0"] ? root["cam0"] : root;
  if (placement["T_cam_imu"]) {
    calibration.T_C_I = ReadTransform(placement["T_cam_imu"], path);
  }
  if (placement["timeshift_cam_imu"]) {
    const std::optional<double> shift = YamlNumber(placement["timeshift_cam_imu"]);
    if (!shift) {
      throw std::runtime_error(path + ": timeshift_cam_imu must be a number [s]");
    }
    calibration.time_shift_s = *shift;
  }
  return calibration;
}

void WriteImuCalibration(const std::string& path, const ImuCalibration& calibration) {
  std::ostringstream out;
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  out << "# An IMU's calibration in Kalibr's names (imu.yaml and camchain-imucam.yaml).\n";
  out << "accelerometer_noise_density: " << calibration.noise.accel_noise_density << "\n";
  out << "accelerometer_random_walk: " << calibration.noise.accel_random_walk << "\n";
  out << "gyroscope_noise_density: " << calibration.noise.gyro_noise_density << "\n";
  out << "gyroscope_random_walk: " << calibration.noise.gyro_random_walk << "\n";
  out << "update_rate: " << calibration.update_rate_hz << "\n";
  out << "# Maps points in the IMU's frame into the camera's (optical) frame.\n";
  out << "T_cam_imu:\n";
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = calibration.T_C_I.RotationMatrix();
  T.topRightCorner<3, 1>() = calibration.T_C_I.translation();
  for (int r = 0; r < 4; ++r) {
    out << "  - [" << T(r, 0) << ", " << T(r, 1) << ", " << T(r, 2) << ", " << T(r, 3) << "]\n";
  }
  out << "# t_imu = t_cam + timeshift_cam_imu [s]\n";
  out << "timeshift_cam_imu: " << calibration.time_shift_s << "\n";
  WriteFileAtomically(path, out.str());
}

}  // namespace mbfuse
