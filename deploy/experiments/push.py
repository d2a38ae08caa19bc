#!/usr/bin/env python3
"""`deploy/stork experiment push`: force x duration grid of pushes on the torso (0.8 m above the
ground, like the ball), from the front (-x) and the side (-y), both schemes, in the in-process loop
(build/bin/stork-exp-push). A survival map per direction with the capture-point bound, summary.json
and report.md in results/push/ (docs/experiments.md)."""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exp_common as ec  # noqa: E402

SCHEMES = ["tpmpc", "wbc-only"]
# Default grid (docs/experiments.md): 6 forces x 4 durations per direction and scheme, 96 runs,
# spanning the capture-point bounds (front ~20 N s / ~81 N static, side ~9 N s / ~37 N static).
DURATIONS = [0.05, 0.1, 0.2, 0.4]                                    # [s]
FORCES = {"front": [50.0, 100.0, 150.0, 200.0, 300.0, 400.0],        # [N]; impulses 2.5 .. 160 N s
          "side": [20.0, 40.0, 60.0, 100.0, 150.0, 200.0]}           # [N]; impulses 1 .. 80 N s
PUSH_TIME = 3.0   # push start [s]: the one-foot stance starts at ~1.8 s, the TP-MPC plan is active
DURATION = 6.6    # push start + longest push + the simulator's 3 s recovery window + margin


def floats(text):
    try:
        v = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: '{text}'")
    if not v or any(x <= 0 for x in v):
        raise argparse.ArgumentTypeError(f"needs positive numbers: '{text}'")
    return v


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="deploy/stork experiment push",
                                 description="force x duration grid of torso pushes, both schemes")
    ap.add_argument("--forces-front", type=floats, default=FORCES["front"], metavar="F1,F2,..",
                    help="frontal push forces [N] (default %(default)s)")
    ap.add_argument("--forces-side", type=floats, default=FORCES["side"], metavar="F1,F2,..",
                    help="side push forces [N] (default %(default)s)")
    ap.add_argument("--durations", type=floats, default=DURATIONS, metavar="T1,T2,..",
                    help="push durations [s] (default %(default)s)")
    ap.add_argument("--push-time", type=float,
                    default=float(os.environ.get("STORK_EXP_HIT_TIME", PUSH_TIME)),
                    help="push start [s] (default %(default)s; env STORK_EXP_HIT_TIME)")
    ap.add_argument("--duration", type=float,
                    default=float(os.environ.get("STORK_EXP_DURATION", DURATION)),
                    help="simulated time per run [s] (default %(default)s; env STORK_EXP_DURATION)")
    ap.add_argument("--quick", action="store_true", default=bool(os.environ.get("STORK_EXP_QUICK")),
                    help="development: the middle 2 x 2 of the grid")
    a = ap.parse_args(argv)
    if a.push_time < 0 or a.duration <= a.push_time + max(a.durations):
        ap.error(f"--duration ({a.duration}) must exceed --push-time ({a.push_time}) + the longest push")
    if a.quick:
        a.durations = a.durations[1:3] or a.durations
        a.forces_front = a.forces_front[2:4] or a.forces_front
        a.forces_side = a.forces_side[2:4] or a.forces_side
    return a


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    FORCES = {"front": args.forces_front, "side": args.forces_side}
    DURATIONS, PUSH_TIME, DURATION = args.durations, args.push_time, args.duration
    out = os.path.join(os.environ.get("STORK_RESULTS_DIR", os.path.join(ec.ROOT, "results")), "push")
    runs_dir = os.path.join(out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    t0 = time.monotonic()
    grid = [(s, d, f, T) for d in ("front", "side") for s in SCHEMES for f in FORCES[d] for T in DURATIONS]
    progress = ec.Progress(len(grid), "push")

    def one(s, d, f, T):
        tag = f"{s}_{d}_{f:g}N_{T:g}s"
        j = os.path.join(runs_dir, tag + ".json")
        res = ec.run_json(ec.push_cmd(s, d, f, T, PUSH_TIME, DURATION, j), j, progress, tag)
        return ec.run_record(res, s, d, push={"force_N": f, "duration_s": T})

    with ec.pool() as ex:
        runs = [fu.result() for fu in [ex.submit(one, *g) for g in grid]]
    wall = time.monotonic() - t0

    # Capture-point bound: with the stand planner's CoM target over the sole centre (com_offset
    # x = y = 0 in wbc.yaml) d is half the sole in the push direction; z from the CoM target height.
    z = 0.60
    bounds = {"front": ec.capture_point_bound([0.0, 0.0, z], [0.0, 0.0], "front"),
              "side": ec.capture_point_bound([0.0, 0.0, z], [0.0, 0.0], "side")}
    limits = []
    for s in SCHEMES:
        for d in ("front", "side"):
            ok = [r["impulse_Ns"] for r in runs if r["scheme"] == s and r["direction"] == d and r["survived"]]
            limits.append({"scheme": s, "direction": d, "max_survivable_mass_kg": None,
                           "max_survivable_impulse_Ns": max(ok) if ok else None})
    summary = {"experiment": "push", "estimator": ec.ESTIMATOR, "push_time_s": PUSH_TIME,
               "duration_s": DURATION, "wall_s": wall, "workers": ec.WORKERS,
               "capture_point_bound": bounds, "runs": runs, "limits": limits}
    ec.write_json(os.path.join(out, "summary.json"), summary)
    for d, b in bounds.items():
        b["static_force_bound_N"] = ec.ROBOT_MASS * ec.G * b["d_m"] / b["z_com_m"]
    summary["grid"] = {"forces_N": FORCES, "durations_s": DURATIONS}
    ec.write_json(os.path.join(out, "summary.json"), summary)
    import plots
    figs = [plots.survival_map(out, d, runs, bounds[d]["impulse_bound_Ns"], FORCES[d], DURATIONS,
                               bounds[d]["static_force_bound_N"]) for d in ("front", "side")]
    L = ["# Push survival maps\n",
         f"Generated by `deploy/stork experiment push` in {wall:.0f} s ({ec.WORKERS} workers), estimator "
         f"`{ec.ESTIMATOR}`, push on the torso at 0.8 m height starting at t = {PUSH_TIME} s, runs of {DURATION} s.\n",
         "| scheme | direction | force [N] | duration [s] | impulse [N s] | survived | failure | max CoM excursion [m] |",
         "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        p = r["push"]
        L.append(f"| {r['scheme']} | {r['direction']} | {p['force_N']:g} | {p['duration_s']:g} | "
                 f"{r['impulse_Ns'] if r['impulse_Ns'] is None else format(r['impulse_Ns'], '.2f')} | "
                 f"{'yes' if r['survived'] else 'NO'} | {r['failure_reason']} | "
                 f"{r['max_com_excursion_m'] if r['max_com_excursion_m'] is None else format(r['max_com_excursion_m'], '.3f')} |")
    L.append("\n## Capture-point bound (ankle-only)\n")
    for d, b in bounds.items():
        L.append(f"- {d}: z_CoM {b['z_com_m']:.2f} m, d {b['d_m']:.3f} m, omega {b['omega_per_s']:.2f} 1/s, "
                 f"v_max {b['v_max_mps']:.3f} m/s, impulse bound {b['impulse_bound_Ns']:.2f} N s "
                 "(an impulsive push; long pushes are bounded by the force instead: F_max = m g d / z_CoM = "
                 f"{b['static_force_bound_N']:.0f} N for a static lean)")
    L.append("\n## Limits\n")
    for lim in limits:
        L.append(f"- {lim['scheme']} {lim['direction']}: largest survived impulse "
                 f"{'none survived' if lim['max_survivable_impulse_Ns'] is None else format(lim['max_survivable_impulse_Ns'], '.2f') + ' N s'}")
    L.append("\n## Figures\n")
    for f, cap in figs:
        L.append(f"![{cap}]({f})\n\n*{cap}*\n")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    sys.stderr.write(f"push: {len(runs)} runs in {wall:.0f} s; wrote {out}\n")
    print(os.path.join(out, "report.md"))


if __name__ == "__main__":
    main()
