#!/usr/bin/env bash
# The Stork demo (called by `deploy/stork demo` after setup and build): starts every process in
# lockstep, lets the robot go from double support to its one-foot stance, hits it with a frontal
# ball under both schemes, records everything with stork-bag, and writes a report with a results
# table and plots. Prints where the report is. Masses: 4.5 kg, which both schemes survive, and
# 6 kg, which TP-MPC survives and WBC-only does not (the paper's finding; on this robot the margin is
# thin: with the Kalman filter tpmpc survives up to 6.01 kg, wbc-only up to 5.99 kg, docs/wbc.md
# "Ball limits, session 5"; 6 kg is inside that 0.02 kg band; lockstep makes the run deterministic).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${STORK_BUILD_DIR:-$ROOT/build}"
BIN="$BUILD_DIR/bin"
STORK="$ROOT/deploy/stork"
OUT="${STORK_DEMO_DIR:-$ROOT/results/demo}"
MASSES=(${STORK_DEMO_MASSES:-4.5 6})        # frontal ball masses [kg]
SCHEMES=(tpmpc wbc-only)
HIT_AT="${STORK_DEMO_HIT_AT:-4.0}"          # simulation time of the ball's release [s]
DURATION="${STORK_DEMO_DURATION:-8.5}"      # simulated seconds per run

say() { printf '\033[1mdemo:\033[0m %s\n' "$*"; }

for exe in stork-sim stork-disturb stork-bag; do
  [[ -x "$BIN/$exe" ]] || { echo "demo: $BIN/$exe is missing; run deploy/stork build" >&2; exit 1; }
done
if [[ ! -x "$BIN/stork-wbc" ]]; then
  say "the balance stack (stork-wbc) is not built: the joint PD hold commander stands in for it"
fi

rm -rf "$OUT"
mkdir -p "$OUT"
# A private DDS domain, so a demo never talks to another Stork on this machine.
export STORK_DOMAIN_ID="${STORK_DOMAIN_ID:-$((100 + RANDOM % 100))}"
say "DDS domain $STORK_DOMAIN_ID; results in $OUT"

cleanup() { "$STORK" down >/dev/null 2>&1 || true; }
trap cleanup EXIT

start=$(date +%s)
for scheme in "${SCHEMES[@]}"; do
  for mass in "${MASSES[@]}"; do
    run="$scheme-${mass}kg"
    say "run $run: stand on one foot, ball $mass kg from the front released at t=$HIT_AT s"
    "$STORK" up --mode lockstep --scheme "$scheme" --duration "$DURATION" --record >"$OUT/$run.up.log"
    sim_pid="$(cat "$(readlink -f "$ROOT/runs/current")/stork-sim.pid")"
    if "$BIN/stork-disturb" ball --mass "$mass" --from front --at "$HIT_AT" --wait --timeout 300 \
        >"$OUT/$run.disturb.txt" 2>&1; then
      sed 's/^/  /' "$OUT/$run.disturb.txt"
    else
      say "run $run: no final report from the simulator (see $OUT/$run.disturb.txt)"
    fi
    # The simulator ends by itself after DURATION simulated seconds.
    for _ in $(seq 600); do kill -0 "$sim_pid" 2>/dev/null || break; sleep 0.2; done
    rundir="$(readlink -f "$ROOT/runs/current")"
    "$STORK" down >/dev/null
    cp "$rundir/stork-sim.log" "$OUT/$run.sim.log"
    cp "$rundir/run.mcap" "$OUT/$run.mcap"
    "$BIN/stork-bag" export "$OUT/$run.mcap" -o "$OUT/$run.csv" \
      --topics stork/ground_truth,stork/swing_plan,stork/disturbance_report >/dev/null
  done
done
say "runs took $(( $(date +%s) - start )) s"

/usr/bin/python3 "$ROOT/deploy/demo_report.py" "$OUT" --hit-at "$HIT_AT"
say "report: $OUT/report.md"
