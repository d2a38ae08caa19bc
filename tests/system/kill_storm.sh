#!/usr/bin/env bash
# kill_storm.sh BIN_DIR KILLS OUT_DIR: does a SIGKILLed peer take stork-sim down? (docs/realtime.md
# "A killed peer and shared memory"; a diagnosis tool, not run by ctest.)
# stork-sim runs realtime while a stork-hold-commander (it reads SensorData and writes
# JointCommand, like the estimator and the WBC together) is SIGKILLed 20-300 ms after its commands
# reach the simulator, restarted, KILLS times. Prints whether the simulator survived.
# Scheduling: $SIM_WRAP / $CMD_WRAP prefix the two commands (default as `deploy/stork up`:
# "chrt -f 80 taskset -c 1" / "chrt -f 70 taskset -c 0"; "taskset -c 0" for both makes the lock
# holder get preempted, the case that showed the fault within a few kills). $STORK_DOMAIN_ID
# (default 151). Processes are stopped by PID; the shared-memory files the run created and that no
# live process maps are removed at the end.
set -u
[[ $# -eq 3 ]] || { echo "usage: $0 BIN_DIR KILLS OUT_DIR" >&2; exit 2; }
bin="$1"; kills="$2"; out="$3"
[[ -x "$bin/stork-sim" && -x "$bin/stork-hold-commander" ]] || { echo "$0: no stork-sim/stork-hold-commander in $bin" >&2; exit 2; }
[[ "$kills" =~ ^[0-9]+$ ]] || { echo "$0: KILLS must be a number, got '$kills'" >&2; exit 2; }
mkdir -p "$out" && cd "$out" || exit 2
export STORK_DOMAIN_ID="${STORK_DOMAIN_ID:-151}"
read -r -a sim_wrap <<<"${SIM_WRAP:-chrt -f 80 taskset -c 1}"
read -r -a cmd_wrap <<<"${CMD_WRAP:-chrt -f 70 taskset -c 0}"
before="$(ls /dev/shm | sort)"
"${sim_wrap[@]}" "$bin/stork-sim" --mode realtime --duration 3600 --startup-timeout 60 >sim.log 2>&1 &
sim=$!
cmd=""
start_cmd() { "${cmd_wrap[@]}" "$bin/stork-hold-commander" --mode realtime --log-level warn >>cmd.log 2>&1 & cmd=$!; }
resumed() { grep -c "safe mode ended" sim.log; }
start_cmd
sleep 3
done_kills=0 n0=0 waited=0
for i in $(seq 1 "$kills"); do
  kill -0 "$sim" 2>/dev/null || break
  if ((i > 1)); then  # the restarted commander's commands reach the simulator again
    while [[ $(resumed) -le $n0 ]] && ((waited < 300)) && kill -0 "$sim" 2>/dev/null; do
      sleep 0.05; waited=$((waited + 1))
    done
    sleep "0.$(printf '%03d' $((20 + RANDOM % 280)))"
  fi
  n0=$(resumed) waited=0
  kill -9 "$cmd" 2>/dev/null; wait "$cmd" 2>/dev/null
  done_kills=$i
  start_cmd
done
sleep 2.5  # past the 1 s lock timeout and the 2 s participant lease of the last kill
alive=0; kill -0 "$sim" 2>/dev/null && alive=1
kill -TERM "$cmd" 2>/dev/null; wait "$cmd" 2>/dev/null
kill -TERM "$sim" 2>/dev/null; wait "$sim" 2>/dev/null; rc=$?
mapped="$(cat /proc/[0-9]*/maps 2>/dev/null | grep -o '/dev/shm/[^ ]*' | sort -u)"
for f in $(comm -13 <(echo "$before") <(ls /dev/shm | sort)); do
  grep -qxF "/dev/shm/$f" <<<"$mapped" || rm -f "/dev/shm/$f"
done
echo "kills $done_kills, simulator alive after them: $alive (exit $rc); commands resumed $(resumed) times;" \
     "$(grep -m1 -o 'Interprocess mutex timeout[^?]*?' sim.log || echo 'no interprocess lock timeout')"
