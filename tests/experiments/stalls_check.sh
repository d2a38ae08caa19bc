#!/usr/bin/env bash
# `deploy/stork experiment stalls` end to end on a small set (2 configurations x 6 patterns, ~10 s):
# bad arguments exit 2 naming the argument; a run writes summary.json whose table counts every run
# of each family once, with survived <= runs, and report.md with one row per configuration.
set -euo pipefail
root="$1" build="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
py=/usr/bin/python3; [[ -x "$py" ]] || py="$(command -v python3)"
script="$root/deploy/experiments/stalls.py"

for bad in "--configs 3:x" "--configs=-1:0" "--short=-1" "--single-times 9"; do
  # shellcheck disable=SC2086
  rc=0; STORK_BUILD_DIR="$build" STORK_RESULTS_DIR="$out" "$py" "$script" $bad >"$out/bad.out" 2>&1 || rc=$?
  [[ $rc == 2 ]] || { echo "FAIL: '$bad' exited $rc, expected 2"; exit 1; }
  flag="${bad%% *}"; flag="${flag%%=*}"
  grep -q "error: argument $flag" "$out/bad.out" || { echo "FAIL: '$bad': no message naming it"; cat "$out/bad.out"; exit 1; }
done

STORK_BUILD_DIR="$build" STORK_RESULTS_DIR="$out" STORK_EXP_WORKERS=2 \
  "$py" "$script" --configs 15:30,3:0 --short 2 --long 1 --single-times 2.0 >"$out/run.out" 2>"$out/run.err" ||
  { echo "FAIL: the run exited non-zero"; cat "$out/run.err"; exit 1; }
"$py" - "$out/stalls" <<'PY'
import json, sys
d = json.load(open(sys.argv[1] + "/summary.json"))
fam = {"short stalls": 2, "longer stalls": 1, "one 40-tick stall": 1, "one 100-tick stall": 1,
       "one 200-tick stall": 1}
assert [(r["hold_ticks"], r["ramp_ticks"]) for r in d["table"]] == [(15, 30), (3, 0)], d["table"]
assert len(d["runs"]) == 2 * sum(fam.values()), len(d["runs"])
for row in d["table"]:
    assert row["runs"] == fam, row
    for name, n in row["survived"].items():
        runs = [r for r in d["runs"] if (r["hold_ticks"], r["ramp_ticks"]) == (row["hold_ticks"], row["ramp_ticks"])
                and r["family"] == name]
        assert n == sum(r["survived"] for r in runs) and 0 <= n <= fam[name], (name, n)
    assert row["survived_all"] == sum(row["survived"].values())
for r in d["runs"]:
    assert r["stalls"] and all(s["ticks"] >= 3 for s in r["stalls"]), r
    assert r["survived"] == (r["failure_reason"] == "none"), r
    if r["family"].startswith("one "):
        assert r["stalls"] == [{"time_s": 2.0, "ticks": int(r["family"].split()[1].split("-")[0])}], r
report = open(sys.argv[1] + "/report.md").read()
assert report.count("\n| 15 | 30 |") == 1 and report.count("\n| 3 | 0 |") == 1, report
print("stalls experiment: summary.json and report.md consistent;", [(r["hold_ticks"], r["survived_all"], r["runs_all"]) for r in d["table"]])
PY
