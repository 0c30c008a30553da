#!/usr/bin/env bash
# Installs what view_graph_nav needs from Debian 12's own packages (ROS 1 included). Idempotent and
# quick when everything is present; uses sudo only when not root. Run by `make demo`, `make test` and
# `make build`.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake pkg-config
  # ROS 1 (Debian's packaging): catkin, roscpp, message generation, roslaunch/rostest, rospy, tools
  ros-core-dev catkin python3-catkin-pkg python3-rostest librostest-dev python3-rospy python3-roslaunch
  ros-message-generation
  libstd-msgs-dev libstd-srvs-dev libgeometry-msgs-dev libnav-msgs-dev libsensor-msgs-dev
  libvisualization-msgs-dev libros-rosgraph-msgs-dev libactionlib-dev libactionlib-msgs-dev python3-actionlib
  libtf2-dev libtf2-ros-dev libtf2-geometry-msgs-dev python3-tf2-ros
  python3-nav-msgs python3-std-srvs python3-sensor-msgs python3-visualization-msgs python3-geometry-msgs
  rviz
  # the core's libraries
  libeigen3-dev libbox2d-dev libopencv-dev libyaml-cpp-dev libcli11-dev libceres-dev libsuitesparse-dev
  # tests and benchmarks
  libgtest-dev google-mock libbenchmark-dev
  # rviz screenshots without a display
  xvfb
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
