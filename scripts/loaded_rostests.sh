#!/usr/bin/env bash
# Runs rostests N times each beside K CPU-bound processes (`yes > /dev/null`) and prints one line per
# run: the test, pass/fail, wall seconds, the achieved real-time factor from arena_sim's last report and
# whether any move timed out. Issue 11's check that runs through the nodes hold under load.
#
#   scripts/loaded_rostests.sh [-n RUNS] [-k BUSY] TEST.test [TEST.test ...]
#
# Needs a built workspace (build/devel/setup.bash). Logs go to build/loaded_runs/<test>_<i>.log.
runs=10
busy=2
while getopts "n:k:" opt; do
  case "$opt" in
    n) runs="$OPTARG" ;;
    k) busy="$OPTARG" ;;
    *) echo "usage: $0 [-n RUNS] [-k BUSY] TEST.test ..." >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -gt 0 ] || { echo "usage: $0 [-n RUNS] [-k BUSY] TEST.test ..." >&2; exit 2; }

root="$(cd "$(dirname "$0")/.." && pwd)"
[ -f "$root/build/devel/setup.bash" ] || { echo "$0: build/devel/setup.bash missing: run make build" >&2; exit 2; }
# shellcheck disable=SC1091
source "$root/build/devel/setup.bash"
set -u
export ROS_HOME="$root/build/ros_home" ROS_LOG_DIR="$root/build/ros_home/log"
logs="$root/build/loaded_runs"
mkdir -p "$logs" "$ROS_LOG_DIR"

pids=()
for _ in $(seq 1 "$busy"); do
  yes > /dev/null &
  pids+=($!)
done
trap 'kill "${pids[@]}" 2>/dev/null' EXIT

failures=0
for test in "$@"; do
  name="$(basename "$test" .test)"
  passed=0
  for i in $(seq 1 "$runs"); do
    log="$logs/${name}_${i}.log"
    start=$(date +%s)
    rostest --text view_graph_nav "$test" > "$log" 2>&1
    rc=$?
    wall=$(( $(date +%s) - start ))
    # arena_sim's periodic report, in the node's log of this launch (its run id is in the rostest log).
    run_id=$(grep -o "setting /run_id to [0-9a-f-]*" "$log" | head -1 | awk '{print $4}')
    rtf=$(cat "$log" "$ROS_LOG_DIR/$run_id"/arena_sim*.log 2>/dev/null | grep -o "real-time factor [0-9.]* (target" |
          tail -1 | awk '{print $3}')
    timed_out=$(grep -c "timed out" "$log")
    load=$(cut -d' ' -f1 /proc/loadavg)
    if [ "$rc" -eq 0 ] && grep -q "SUMMARY" "$log" && grep -q "\* RESULT: SUCCESS" "$log"; then
      verdict=passed
      passed=$((passed + 1))
    else
      verdict=FAILED
      failures=$((failures + 1))
    fi
    echo "$name run $i: $verdict, wall ${wall} s, RTF ${rtf:-?}, 'timed out' lines $timed_out, load $load"
  done
  echo "$name: $passed of $runs passed beside $busy busy processes"
done
exit $((failures > 0))
