#!/usr/bin/env bash
# The achievable real-time factor of the ROS nodes at rate 0 (as fast as possible): arena_sim alone,
# then arena_sim + panorama_renderer + odometry. Runs each for WALL_S wall-clock seconds on its own
# roscore and reads /clock at the start and the end.
set -eo pipefail
cd "$(dirname "$0")/.."
source build/devel/setup.bash
export ROS_HOME="$PWD/build/ros_home"
WALL_S=${WALL_S:-15}
PORT=${PORT:-11471}
export ROS_MASTER_URI="http://127.0.0.1:${PORT}"

roscore -p "$PORT" > /dev/null 2>&1 &
CORE=$!
trap 'kill $CORE 2>/dev/null || true; wait 2>/dev/null || true' EXIT
for _ in $(seq 50); do rostopic list > /dev/null 2>&1 && break; sleep 0.2; done

clock_now() { rostopic echo -n 1 /clock 2>/dev/null | awk '/secs:/ && !/nsecs/ {s=$2} /nsecs:/ {n=$2} END {printf "%.3f", s + n / 1e9}'; }

measure() {
  local label=$1; shift
  roslaunch view_graph_nav sim.launch rate:=0 "$@" > /dev/null 2>&1 &
  local launch=$!
  for _ in $(seq 100); do rostopic list 2>/dev/null | grep -q /clock && break; sleep 0.2; done
  sleep 2
  local t0 w0 t1 w1
  t0=$(clock_now); w0=$(date +%s.%N)
  sleep "$WALL_S"
  t1=$(clock_now); w1=$(date +%s.%N)
  kill -INT $launch; wait $launch 2>/dev/null || true
  awk -v l="$label" -v t0="$t0" -v t1="$t1" -v w0="$w0" -v w1="$w1" \
    'BEGIN {printf "%-45s real-time factor %.1f (%.1f sim s in %.1f wall s)\n", l, (t1 - t0) / (w1 - w0), t1 - t0, w1 - w0}'
  sleep 1
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
measure "arena_sim alone, rate 0" renderer:=false odometry:=false map_to_odom:=false
measure "arena_sim + panorama_renderer + odometry, rate 0"
