#!/usr/bin/env bash
# Installs the Debian packages mbfuse needs, only those that are missing. Needs root (or sudo).
set -euo pipefail
# Estimator: Ceres, Eigen, SuiteSparse. Frontends: OpenCV (images, features, contrib's rgbd
# odometry), ViSP and its dataset, OpenNI2, Embree (ray casts and closest points). Tools and tests:
# CLI11, nlohmann-json, yaml-cpp (camera.yaml and the config: OpenCV 4.6's YAML parser loops
# on some inputs), GoogleTest, Google Benchmark; Chromium for the results viewer's browser
# test (driven by puppeteer-core from npm, below); Coin (the tracker checks .wrl models with it);
# clang 14 with its runtime (libFuzzer, sanitizers) and clang-tidy for the fuzz and tidy presets.
# ROS 1 (Debian's packages) for mbfuse_node and mbfuse_to_bag: roscpp, rosbag, tf2, the message
# headers, gencpp for the set_pose service, and rosmaster and rosbag play for their tests.
# Building models: IFC++ (IFC2X3 and IFC4) and assimp (glTF), and the locale IFC++ needs.
packages=(cmake ninja-build g++ ccache pkg-config libceres-dev libeigen3-dev libsuitesparse-dev
          libopencv-dev libopencv-contrib-dev libvisp-dev visp-images-data libopenni2-dev
          libembree-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
          nlohmann-json3-dev libyaml-cpp-dev chromium libcoin-dev clang libclang-rt-14-dev clang-tidy
          ros-core-dev librosbag-dev libtf2-ros-dev libmessage-filters-dev libnav-msgs-dev
          libgeometry-msgs-dev libsensor-msgs-dev libdiagnostic-msgs-dev libstd-srvs-dev
          libtf2-msgs-dev python3-gencpp python3-rosmaster python3-rosbag
          libifcplusplus-dev libassimp-dev locales)
command -v npm >/dev/null || packages+=(nodejs npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "dependencies: all installed"
else
  echo "dependencies: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# IFC++ switches to en_US.UTF-8 while it reads a file, and reads nothing where that locale is
# missing (Debian's images have only C and C.UTF-8): generate it once.
if ! locale -a 2>/dev/null | grep -qi '^en_US\.utf-\?8$'; then
  echo "dependencies: generating the en_US.UTF-8 locale (the IFC reader needs it)"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd sed -i 's/^# *en_US.UTF-8 UTF-8/en_US.UTF-8 UTF-8/' /etc/locale.gen
  grep -q '^en_US.UTF-8 UTF-8' /etc/locale.gen || echo 'en_US.UTF-8 UTF-8' | $sudo_cmd tee -a /etc/locale.gen >/dev/null
  $sudo_cmd locale-gen >/dev/null
fi
# The browser test's driver, pinned by tests/browser/package-lock.json (not committed: node_modules).
browser_tests="$(dirname "$0")/../tests/browser"
if [ ! -d "$browser_tests/node_modules/puppeteer-core" ]; then
  echo "dependencies: npm ci in tests/browser (puppeteer-core)"
  (cd "$browser_tests" && npm ci --no-audit --no-fund --loglevel=error)
fi
