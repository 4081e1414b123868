#!/usr/bin/env bash
# Installs the Debian packages mbfuse needs, only those that are missing. Needs root (or sudo).
set -euo pipefail
# Estimator: Ceres, Eigen, SuiteSparse. Frontends: OpenCV (images, features, contrib's rgbd
# odometry), ViSP and its dataset, OpenNI2, Embree (ray casts and closest points). Tools and tests:
# CLI11, nlohmann-json, GoogleTest, Google Benchmark.
packages=(cmake ninja-build g++ ccache pkg-config libceres-dev libeigen3-dev libsuitesparse-dev
          libopencv-dev libopencv-contrib-dev libvisp-dev visp-images-data libopenni2-dev
          libembree-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
          nlohmann-json3-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "dependencies: all installed"
  exit 0
fi
echo "dependencies: installing ${missing[*]}"
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
$sudo_cmd apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
