// SPDX-License-Identifier: BSD-3-Clause
// The IMU's files: EuRoC/TUM-VI readings and a Kalibr calibration, round trips and bad input.
#include "mbfuse/io/imu_file.h"

#include <gtest/gtest.h>

#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;
using testing::WriteText;

// What `read` throws once `text` is in `path`, or "no error".
template <typename Read>
std::string ErrorReading(const std::string& path, const std::string& text, Read read) {
  WriteText(path, text);
  try {
    read(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ImuFile, ReadingsRoundTripExactly) {
  const TempDir dir;
  std::vector<ImuSample> samples(3);
  for (int k = 0; k < 3; ++k) {
    samples[k].t_ns = 1'000'000'000LL + k * 5'000'000LL;
    samples[k].gyro = Eigen::Vector3d(0.1 * k, -1.0 / 3.0, 1e-7);
    samples[k].accel = Eigen::Vector3d(0.2, 9.80665 + k, -M_PI);
  }
  WriteImuCsv(dir / "imu.txt", samples);
  const std::vector<ImuSample> read = ReadImuCsv(dir / "imu.txt");
  ASSERT_EQ(read.size(), 3U);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(read[k].t_ns, samples[k].t_ns);
    EXPECT_EQ(read[k].gyro, samples[k].gyro);
    EXPECT_EQ(read[k].accel, samples[k].accel);
  }
}

TEST(ImuFile, ReadsEurocWithSpacesAndComments) {
  const TempDir dir;
  WriteText(dir / "data.csv",
            "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
            "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\r\n"
            "1403636579758555392,-0.099134701513277898,0.14730578886832138,0.02722713633111154,"
            "8.1476917083333333,-0.37592158333333331,-2.4026292499999999\r\n"
            "\n"
            "1403636579763555584, -0.1, 0.15, 0.03, 8.1, -0.4, -2.4\n");
  const std::vector<ImuSample> read = ReadImuCsv(dir / "data.csv");
  ASSERT_EQ(read.size(), 2U);
  EXPECT_EQ(read[0].t_ns, 1403636579758555392LL);
  EXPECT_DOUBLE_EQ(read[0].accel.x(), 8.1476917083333333);
  EXPECT_DOUBLE_EQ(read[1].gyro.z(), 0.03);
}

// mbfuse_gen's imu_biases.txt (space-separated, a comment line first), as the generator writes it.
TEST(ImuFile, ReadsTheSimulatorsBiases) {
  const TempDir dir;
  WriteText(dir / "imu_biases.txt",
            "# t_ns b_g_x b_g_y b_g_z [rad/s] b_a_x b_a_y b_a_z [m/s^2]: the simulated biases\n"
            "0 -0.0027 -0.0081 0.0004 -0.068 -0.0147 0.0087\n"
            "5000000 -0.0026 -0.0080 0.0005 -0.067 -0.0146 0.0088\n");
  const std::vector<ImuBiasSample> biases = ReadImuBiases(dir / "imu_biases.txt");
  ASSERT_EQ(biases.size(), 2U);
  EXPECT_EQ(biases[1].t_ns, 5000000);
  EXPECT_DOUBLE_EQ(biases[0].gyro.y(), -0.0081);
  EXPECT_DOUBLE_EQ(biases[1].accel.z(), 0.0088);
  EXPECT_NE(ErrorReading(dir / "bad.txt", "0 1 2 3\n", ReadImuBiases).find("bad.txt:1:"),
            std::string::npos);
}

TEST(ImuFile, BadReadingsNameTheirLine) {
  const TempDir dir;
  const auto error_of = [&](const std::string& text) {
    return ErrorReading(dir / "imu.txt", text, ReadImuCsv);
  };
  EXPECT_NE(error_of("10,1,2,3,4,5\n").find("imu.txt:1: expected 7 values"), std::string::npos);
  EXPECT_NE(error_of("# c\n10,1,2,3,4,5,6,7\n").find(":2: more than 7"), std::string::npos);
  EXPECT_NE(error_of("10,1,2,3,4,5,nan\n").find(":1: a reading is not finite"), std::string::npos);
  EXPECT_NE(error_of("10,1,2,3,4,5,6\n10,1,2,3,4,5,6\n").find(":2: the stamp does not increase"),
            std::string::npos);
  EXPECT_NE(error_of("x,1,2,3,4,5,6\n").find(":1: expected a stamp"), std::string::npos);
  EXPECT_NE(error_of("# only a header\n").find("no IMU reading"), std::string::npos);
  EXPECT_THROW(ReadImuCsv(dir / "missing.txt"), std::runtime_error);
}

TEST(ImuFile, CalibrationRoundTripsAndReadsKalibrsCamchain) {
  const TempDir dir;
  ImuCalibration calibration;
  calibration.noise.gyro_noise_density = 1.1e-4;
  calibration.noise.accel_noise_density = 2.2e-3;
  calibration.noise.gyro_random_walk = 3.3e-5;
  calibration.noise.accel_random_walk = 4.4e-4;
  calibration.update_rate_hz = 400.0;
  calibration.T_C_I =
      Pose3(Eigen::Vector3d(0.01, -0.02, 0.03),
            Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())));
  calibration.time_shift_s = -0.0042;
  WriteImuCalibration(dir / "imu.yaml", calibration);
  const ImuCalibration read = ReadImuCalibration(dir / "imu.yaml");
  EXPECT_EQ(read.noise.gyro_noise_density, 1.1e-4);
  EXPECT_EQ(read.noise.accel_random_walk, 4.4e-4);
  EXPECT_EQ(read.update_rate_hz, 400.0);
  EXPECT_EQ(read.time_shift_s, -0.0042);
  EXPECT_LT((read.T_C_I.translation() - calibration.T_C_I.translation()).norm(), 1e-15);
  EXPECT_LT(read.T_C_I.rotation().angularDistance(calibration.T_C_I.rotation()), 1e-12);

  // Kalibr's camchain-imucam.yaml nests the placement under cam0.
  WriteText(dir / "kalibr.yaml",
            "accelerometer_noise_density: 0.0028\naccelerometer_random_walk: 0.00086\n"
            "gyroscope_noise_density: 0.00016\ngyroscope_random_walk: 0.000022\n"
            "cam0:\n  T_cam_imu:\n  - [0, -1, 0, 0.01]\n  - [0, 0, -1, 0.02]\n"
            "  - [1, 0, 0, -0.03]\n  - [0, 0, 0, 1]\n  timeshift_cam_imu: 0.005\n");
  const ImuCalibration kalibr = ReadImuCalibration(dir / "kalibr.yaml");
  EXPECT_EQ(kalibr.time_shift_s, 0.005);
  EXPECT_LT((kalibr.T_C_I * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0.01, 0.02, 0.97)).norm(),
            1e-12);
  EXPECT_EQ(kalibr.update_rate_hz, 200.0);  // Not given: the default.
}

TEST(ImuFile, BadCalibrationsSayWhichKey) {
  const TempDir dir;
  const std::string noise =
      "accelerometer_noise_density: 0.0028\naccelerometer_random_walk: 0.00086\n"
      "gyroscope_noise_density: 0.00016\n";
  const auto error_of = [&](const std::string& text) {
    return ErrorReading(dir / "imu.yaml", text, ReadImuCalibration);
  };
  EXPECT_NE(error_of(noise).find("gyroscope_random_walk must be a number > 0"), std::string::npos);
  EXPECT_NE(error_of(noise + "gyroscope_random_walk: -1\n").find("gyroscope_random_walk"),
            std::string::npos);
  EXPECT_NE(error_of(noise + "gyroscope_random_walk: 2e-5\nT_cam_imu: [[1, 0, 0, 0]]\n")
                .find("4 rows of 4"),
            std::string::npos);
  EXPECT_NE(error_of(noise + "gyroscope_random_walk: 2e-5\nT_cam_imu:\n  - [2, 0, 0, 0]\n"
                             "  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n")
                .find("not a rigid transform"),
            std::string::npos);
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
}

}  // namespace
}  // namespace mbfuse
