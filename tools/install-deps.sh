#!/usr/bin/env bash
# Installs the Debian 12 packages seatwin needs to build and test (apt-get only, idempotent).
# Usage: tools/install-deps.sh [--bench]   (--bench adds the benchmark-only packages, e.g. Open3D)
set -euo pipefail

pkgs=(
  build-essential cmake pkg-config git
  libeigen3-dev
  libembree-dev
  libopenexr-dev
  libopenimageio-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev
  libbullet-dev
  libyaml-cpp-dev
  libcli11-dev
  libceres-dev
  libopencv-dev   # optics/calib_camera_in_air.cpp: chessboard corners and calibrateCamera (core, imgproc, calib3d)
  libpcl-dev      # slam/coarse_registration.cpp: voxel grid, normals, FPFH (the laser SLAM's coarse stage)
  libtbb-dev
  libgtest-dev libgmock-dev
  clang-format-14
  clang-14 libclang-rt-14-dev   # tests/fuzz: libFuzzer and the ASan/UBSan/TSan runtimes (make fuzz, make sanitize)
  python3-numpy python3-matplotlib
  libzstd-dev liblz4-dev   # mcap/: zstd and lz4 chunks
  nodejs                   # tests/mcap: the reference MCAP / ROS 2 clients from npm
  liburdfdom-dev liborocos-kdl-dev   # manip/: URDF models into KDL chains (not libkdl-parser-dev: it pulls ROS 1)
  liboctomap-dev libompl-dev libfcl-dev   # manip/: occupancy map, RRT-Connect, collision checks (issue 21)
  slurm-wlm munge  # the sweeps' Slurm round-trip test starts its own single-node cluster (no services)
)
bench_pkgs=(libbenchmark-dev libopen3d-dev)
# npm: Debian's package, unless the installed nodejs already brings an npm (a nodejs build that bundles it
# conflicts with Debian's npm package)
if ! command -v npm >/dev/null 2>&1; then pkgs+=(npm); fi

if [[ "${1:-}" == "--bench" ]]; then pkgs+=("${bench_pkgs[@]}"); fi

# only call apt-get when something is missing, so repeated runs are fast and offline-safe
missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# --force-unsafe-io: dpkg skips its fsync per file (a fresh CI machine installs ≈ 600 packages; an interrupted
# install is simply rerun)
$SUDO apt-get install -y -qq --no-install-recommends -o Dpkg::Options::=--force-unsafe-io "${missing[@]}"
