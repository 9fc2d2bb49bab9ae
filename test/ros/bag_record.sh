#!/usr/bin/env bash
# ctest: a bag recorded with record:=true holds every node topic and /tf from t = 0 to the end
# of the run, and replays.
#   bag_record.sh DEVEL_SETUP
# Starts its own master on a free port, runs launch/tube_validation.launch with record:=true,
# waits for the recorder to close the bag at the end of the run (scripts/record_run renames
# BAG.active to BAG once closed), stops the launch with SIGINT, then checks `rosbag info` for every
# topic, that the first status is the paused start (t = 0, step 0) and the last the finished run,
# and that `rosbag play` replays it into a fresh master. Every wait is bounded.
set -eo pipefail
set +u; source "$1"; set -u
# A port the kernel reports free (bound and released), not a guess.
PORT=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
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
# The recorder closes the bag at the end of the run (0.05 s at 0.01 x real time: 5 s of wall time
# on an idle machine; up to 240 s allowed for a loaded one).
for _ in $(seq 2400); do [[ -f "${BAG}" ]] && break; sleep 0.1; done
kill -INT "${LAUNCH}"; wait "${LAUNCH}" || true
LAUNCH=""
[[ -f "${BAG}" ]] || { echo "FAIL: no closed bag ${BAG}"; tail -30 "${WORK}/launch.log"; exit 1; }
rosbag info "${BAG}" >"${WORK}/info.txt"
cat "${WORK}/info.txt"
status=0
for topic in /clock /tf /tf_static /deployment/markers /deployment/compartments /deployment/status \
             /deployment/valve_states /deployment/pressure/tube_0 /deployment/pressure/tube_1; do
  if grep -q "^ *\(topics:\)\? *${topic} " "${WORK}/info.txt"; then echo "ok: ${topic}"; else echo "FAIL: ${topic} not in the bag"; status=1; fi
done
# From t = 0 to the end: the first status is the start (step 0, t = 0), the last says finished,
# and /clock starts within a step of 0.
/usr/bin/python3 - "${BAG}" <<'PY' || status=1
import sys, rosbag
statuses = [m for _, m, _ in rosbag.Bag(sys.argv[1]).read_messages(topics=["/deployment/status"])]
clocks = [m.clock.to_sec() for _, m, _ in rosbag.Bag(sys.argv[1]).read_messages(topics=["/clock"])]
ok = True
def check(cond, what):
    global ok
    print(("ok: " if cond else "FAIL: ") + what)
    ok = ok and cond
check(len(statuses) >= 2, "%d status messages" % len(statuses))
if statuses:
    check(statuses[0].steps == 0 and statuses[0].sim_time == 0.0, "first status at step %d, t = %g s" % (statuses[0].steps, statuses[0].sim_time))
    check(statuses[-1].finished, "last status finished (t = %g s)" % statuses[-1].sim_time)
    check(sum(1 for s in statuses if s.finished) == 1, "nothing recorded after the end")
# /clock from the start: at most one step (9.7e-6 s) late. rospy's own /clock subscriber (under
# use_sim_time), whose queue of one the recorder's shares, may drop the t = 0 message published
# right before the first step's.
check(bool(clocks) and clocks[0] <= 1.5e-5, "first /clock %s" % (clocks[0] if clocks else None))
sys.exit(0 if ok else 1)
PY
# Replay: the status comes back out of the bag (the launch has stopped: only the bag publishes).
rosbag play -q "${BAG}" >/dev/null 2>&1 & PLAY=$!
if timeout 20 rostopic echo -n 1 /deployment/status/sim_time >/dev/null 2>&1; then echo "ok: replayed"; else echo "FAIL: replay"; status=1; fi
kill "${PLAY}" 2>/dev/null || true
PLAY=""
echo "$([[ ${status} -eq 0 ]] && echo 1 || echo 0) passed, $([[ ${status} -eq 0 ]] && echo 0 || echo 1) failed"
exit ${status}
