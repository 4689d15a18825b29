#!/usr/bin/env bash
# Installs the Debian 12 packages fruitcover needs (only those missing; `apt-get update` once;
# clang-19 builds the sanitizer and fuzzing configuration),
# then configures and builds into the given build folder. Each -dev package below ships the CMake
# config (or pkg-config file) that cmake/Dependencies.cmake finds; OpenCV's config comes only with
# the full libopencv-dev.
#   usage: scripts/setup.sh [BUILD_DIR] [extra cmake arguments...]
#   FRUITCOVER_BUILD_TARGET=T builds only target T (default: everything).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-$here/build}"
shift || true

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev liboctomap-dev libembree-dev libassimp-dev libstb-dev
  libopencv-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libode-dev
  libtinyxml2-dev libyaml-cpp-dev libcli11-dev
  libspdlog-dev libfmt-dev libtbb-dev nlohmann-json3-dev
  libplplot-dev plplot-driver-cairo
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-19 libclang-rt-19-dev
  # ROS 1 (Debian's Noetic-compatible packages, ~170 packages): the ROS nodes, roscore and rosbag;
  # the python3-*-msgs packages let `rostopic echo` read fruitcover's topics.
  ros-core-dev libroscpp-dev librosbag-dev libmessage-filters-dev libtf2-ros-dev libtf2-msgs-dev libros-rosgraph-msgs-dev
  libstd-msgs-dev libstd-srvs-dev libsensor-msgs-dev libgeometry-msgs-dev libtrajectory-msgs-dev libvisualization-msgs-dev
  python3-rosbag python3-sensor-msgs python3-geometry-msgs python3-trajectory-msgs python3-visualization-msgs python3-std-srvs
  python3-rostopic python3-rosservice python3-rosparam
  # Python: the fruitcover package (pybind11), its tests (pytest) and examples (NumPy, matplotlib).
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  # The trial viewer: three.js (inlined into each page), chromium for its headless browser test and
  # node for its JavaScript's own tests.
  libjs-three chromium nodejs
  # Slurm: `experiment --slurm` and its test on a real single-node cluster (scripts/slurm-local.sh).
  slurmctld slurmd slurm-client munge
)

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
sudo_cmd=()
[[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)

missing=()
for p in "${packages[@]}"; do
  installed "$p" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "fruitcover setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Optional: ccache speeds up rebuilds of a folder (CMakeLists.txt uses it when found). A machine
# that cannot install it builds without it.
optional=(ccache)
for p in "${optional[@]}"; do
  if ! installed "$p"; then
    if ! DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "$p" > /dev/null 2>&1; then
      echo "fruitcover setup: optional $p not installed (apt could not); building without it" >&2
    fi
  fi
done

jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S "$here" -B "$build_dir" -G Ninja "$@"
target_args=()
[[ -n "${FRUITCOVER_BUILD_TARGET:-}" ]] && target_args=(--target "$FRUITCOVER_BUILD_TARGET")
cmake --build "$build_dir" --parallel "$jobs" "${target_args[@]}"
