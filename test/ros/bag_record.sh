#!/usr/bin/env bash
# ctest: a bag recorded with record:=true holds every node topic and /tf, and replays.
#   bag_record.sh DEVEL_SETUP
# Starts its own master on a free port, runs launch/tube_validation.launch with record:=true for
# a few seconds of wall time, stops it with SIGINT (rosbag closes the bag cleanly), then checks
# `rosbag info` for every topic and that `rosbag play` replays it into a fresh master.
set -eo pipefail
set +u; source "$1"; set -u
PORT=$(( 20000 + RANDOM % 20000 ))
export ROS_MASTER_URI="http://localhost:${PORT}"
WORK="$(mktemp -d /tmp/idp_bag.XXXX)"
BAG="${WORK}/run.bag"
LAUNCH=""; CORE=""; PLAY=""
# Only ever signal our own children (never "kill 0", which would hit the whole process group).
cleanup() {
  [[ -n "${LAUNCH}" ]] && kill -INT "${LAUNCH}" 2>/dev/null
  [[ -n "${PLAY}" ]] && kill "${PLAY}" 2>/dev/null
  [[ -n "${CORE}" ]] && kill "${CORE}" 2>/dev/null
  return 0
}
trap cleanup EXIT
roscore -p "${PORT}" >"${WORK}/roscore.log" 2>&1 & CORE=$!
for _ in $(seq 100); do rostopic list >/dev/null 2>&1 && break; sleep 0.1; done
roslaunch inflatable_deployment tube_validation.launch record:=true bag:="${BAG}" rate:=0.01 \
  set:="['integrator.duration_s=0.05']" >"${WORK}/launch.log" 2>&1 & LAUNCH=$!
sleep 12
kill -INT "${LAUNCH}"; wait "${LAUNCH}" || true
LAUNCH=""
for _ in $(seq 50); do [[ -f "${BAG}" ]] && break; sleep 0.2; done
[[ -f "${BAG}" ]] || { echo "FAIL: no bag ${BAG}"; tail -30 "${WORK}/launch.log"; exit 1; }
rosbag info "${BAG}" >"${WORK}/info.txt"
cat "${WORK}/info.txt"
status=0
for topic in /clock /tf /tf_static /deployment/markers /deployment/compartments /deployment/status \
             /deployment/valve_states /deployment/pressure/tube_0 /deployment/pressure/tube_1; do
  if grep -q "^ *\(topics:\)\? *${topic} " "${WORK}/info.txt"; then echo "ok: ${topic}"; else echo "FAIL: ${topic} not in the bag"; status=1; fi
done
# Replay: the status comes back out of the bag (the launch has stopped: only the bag publishes).
rosbag play -q "${BAG}" >/dev/null 2>&1 & PLAY=$!
if timeout 20 rostopic echo -n 1 /deployment/status/sim_time >/dev/null 2>&1; then echo "ok: replayed"; else echo "FAIL: replay"; status=1; fi
kill "${PLAY}" 2>/dev/null || true
PLAY=""
echo "$([[ ${status} -eq 0 ]] && echo 1 || echo 0) passed, $([[ ${status} -eq 0 ]] && echo 0 || echo 1) failed"
exit ${status}
