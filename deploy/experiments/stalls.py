#!/usr/bin/env python3
"""`deploy/stork experiment stalls`: how the simulator's way of bridging missing commands decides
whether the robot rides through stalls of the controllers' CPU in the lift (docs/realtime.md "Safe
mode"). In the in-process loop (`stork-loop --command-gap`, tpmpc, Kalman filter) each safe-mode
configuration (ticks of zero-order hold of the last command, then the feedforward hold with its PD
gains ramped in over R ticks) runs the same seeded stall patterns:
  - short stalls: 3-25 ticks each, exponentially spaced (mean 0.15 s) over t = 1.5-3.5 s;
  - longer stalls: 3-50 ticks, mean spacing 0.3 s, over the same span;
  - one stall of 40, 100 or 200 ticks starting at each of 13 times from 1.85 to 3.5 s.
Counts of survived runs per family, summary.json and report.md in results/stalls/."""
import argparse
import os
import random
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exp_common as ec  # noqa: E402

# hold:ramp pairs: session 6's setting (3 ticks, full gains at once), the default hold with full
# gains at once, the default (15-tick hold, 30-tick gain ramp).
CONFIGS = "3:0,15:0,15:30"
DURATION = 5.0  # simulated [s]: the lift ends ~3.0 s, the hold is reached
SINGLE_TIMES = [1.85, 1.95, 2.05, 2.15, 2.25, 2.35, 2.45, 2.55, 2.65, 2.75, 2.85, 2.95, 3.5]


def pattern(seed, mean_spacing, max_ticks, start=1.5, end=3.5):
    """Seeded stalls [(time s, ticks)] in [start, end): exponential spacing, uniform lengths >= 3."""
    rng = random.Random(seed)
    t, out = start, []
    while True:
        t += rng.expovariate(1.0 / mean_spacing)
        if t > end:
            return out
        n = rng.randint(3, max_ticks)
        out.append((round(t, 3), n))
        t += n * 1e-3 + 0.002  # the next stall starts after at least 2 controller ticks


def families(n_short, n_long, single_times):
    f = {"short stalls": [pattern(s, 0.15, 25) for s in range(1, n_short + 1)],
         "longer stalls": [pattern(s, 0.3, 50) for s in range(101, 101 + n_long)]}
    for ticks in (40, 100, 200):
        f[f"one {ticks}-tick stall"] = [[(t, ticks)] for t in single_times]
    return f


def count(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: '{text}'")
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {n}")
    return n


def times(text):
    try:
        v = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of times: '{text}'")
    if any(not 0.001 <= t <= DURATION - 0.201 for t in v):
        raise argparse.ArgumentTypeError(f"times must lie in [0.001, {DURATION - 0.201:g}] s: '{text}'")
    return v


def configs(text):
    out = []
    for item in text.split(","):
        try:
            hold, ramp = (int(x) for x in item.split(":"))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected HOLD:RAMP pairs of integers, got '{item}'")
        if hold < 0 or ramp < 0:
            raise argparse.ArgumentTypeError(f"HOLD and RAMP must be >= 0, got '{item}'")
        if (hold, ramp) not in out:  # each configuration once (runs are named by it)
            out.append((hold, ramp))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="deploy/stork experiment stalls",
                                 description="stall patterns in the lift vs the simulator's command hold "
                                             "and safe mode")
    ap.add_argument("--configs", type=configs, default=configs(CONFIGS), metavar="H:R,H:R,..",
                    help="zero-order hold ticks : feedforward-hold gain ramp ticks (default %s)" % CONFIGS)
    ap.add_argument("--short", type=count, default=30, help="short-stall patterns (default %(default)s)")
    ap.add_argument("--long", type=count, default=20, help="longer-stall patterns (default %(default)s)")
    ap.add_argument("--single-times", type=times, default=SINGLE_TIMES, metavar="T1,T2,..",
                    help="start times of the single 40/100/200-tick stalls [s] (default %s)"
                         % ",".join(f"{t:g}" for t in SINGLE_TIMES))
    ap.add_argument("--estimator", choices=["kf", "perfect"], default="kf",
                    help="state estimate of the controllers (default %(default)s)")
    a = ap.parse_args(sys.argv[1:] if argv is None else argv)

    out = os.path.join(os.environ.get("STORK_RESULTS_DIR", os.path.join(ec.ROOT, "results")), "stalls")
    runs_dir = os.path.join(out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    fams = families(a.short, a.long, a.single_times)
    jobs = [(h, r, name, i, p) for (h, r) in a.configs for name, ps in fams.items() for i, p in enumerate(ps)]
    progress = ec.Progress(len(jobs), "stalls")
    t0 = time.monotonic()

    def one(h, r, name, i, p):
        tag = f"h{h}_r{r}_{name.replace(' ', '_')}_{i}"
        j = os.path.join(runs_dir, tag + ".json")
        cmd = [os.path.join(ec.BIN, "stork-loop"), "--scheme", "tpmpc", "--estimator", a.estimator,
               "--duration", str(DURATION), "--config-dir", ec.CONFIG, "--json", j]
        if p:  # a pattern can be empty (no stall before 3.5 s); stork-loop takes these with gaps only
            cmd += ["--hold-ticks", str(h), "--safe-mode-ramp-ticks", str(r)]
        for t, n in p:
            cmd += ["--command-gap", f"{t:.3f}:{n}"]
        s = ec.run_json(cmd, j, progress, tag)
        return {"hold_ticks": h, "ramp_ticks": r, "family": name, "index": i,
                "stalls": [{"time_s": t, "ticks": n} for t, n in p], "survived": bool(s["survived"]),
                "failure_reason": s["failure"],
                "failure_time_s": s.get("failure_time") if s.get("failure_time", -1) >= 0 else None,
                "gap_ticks": s.get("gap_ticks")}

    with ec.pool() as ex:
        runs = [fu.result() for fu in [ex.submit(one, *job) for job in jobs]]
    wall = time.monotonic() - t0
    table = []
    for h, r in a.configs:
        row = {"hold_ticks": h, "ramp_ticks": r, "survived": {}, "runs": {}}
        for name in fams:
            sel = [x for x in runs if x["hold_ticks"] == h and x["ramp_ticks"] == r and x["family"] == name]
            row["survived"][name] = sum(x["survived"] for x in sel)
            row["runs"][name] = len(sel)
        row["survived_all"] = sum(row["survived"].values())
        row["runs_all"] = sum(row["runs"].values())
        table.append(row)
    ec.write_json(os.path.join(out, "summary.json"),
                  {"experiment": "stalls", "estimator": a.estimator, "duration_s": DURATION, "wall_s": wall,
                   "workers": ec.WORKERS, "table": table, "runs": runs})
    names = list(fams)
    L = ["# Stalls in the lift vs the simulator's command hold and safe mode\n",
         f"Generated by `deploy/stork experiment stalls` in {wall:.0f} s ({ec.WORKERS} workers), tpmpc, "
         f"estimator `{a.estimator}`, {DURATION} s runs. Survived runs per stall family; hold = ticks the "
         "simulator applies the last command, ramp = ticks over which the feedforward hold's PD gains "
         "rise (docs/realtime.md \"Safe mode\").\n",
         "| hold [ticks] | ramp [ticks] | " + " | ".join(names) + " | all |",
         "|---|---|" + "---|" * (len(names) + 1)]
    for row in table:
        L.append(f"| {row['hold_ticks']} | {row['ramp_ticks']} | " +
                 " | ".join(f"{row['survived'][n]}/{row['runs'][n]}" for n in names) +
                 f" | {row['survived_all']}/{row['runs_all']} |")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    sys.stderr.write(f"stalls: {len(runs)} runs in {wall:.0f} s; wrote {out}\n")
    print("\n".join(L[2:]))
    print(os.path.join(out, "report.md"))


if __name__ == "__main__":
    main()
