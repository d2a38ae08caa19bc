#!/usr/bin/python3
"""Report of a `deploy/stork demo` run: reads the CSVs that `stork-bag export` wrote for every run
(<run>.csv/stork_ground_truth.csv, stork_disturbance_report.csv, stork_swing_plan.csv) and writes
report.md with the table scheme x ball (survived, impulse, max CoM excursion, recovery time) and
PNG plots of the CoM and the swing foot. Prints the table."""

import argparse
import csv
import math
import os
import sys

# Recovery time (docs/experiments.md, "Recovery time"; the same as stork-loop's RecoveryTime): from
# the ball contact until, for the rest of the run, the horizontal CoM speed stays below
# RECOVERY_SPEED and the horizontal distance to the settled CoM (its mean over the run's last
# SETTLE_WINDOW) below RECOVERY_DISTANCE. Not "back at the pre-hit position": after a large hit the
# CoM settles a few cm away (friction, stance-foot slip), which the survival verdict allows.
RECOVERY_SPEED = 0.05      # [m/s]
RECOVERY_DISTANCE = 0.005  # [m]
SETTLE_WINDOW = 0.5        # [s]


def recovery_time(t, xy, vxy, hit):
    """Seconds from index `hit` until the CoM settled for good, or None (not settled / too short)."""
    if hit is None or t[-1] - t[hit] < SETTLE_WINDOW:
        return None
    tail = [p for ti, p in zip(t, xy) if ti >= t[-1] - SETTLE_WINDOW]
    sx = sum(p[0] for p in tail) / len(tail)
    sy = sum(p[1] for p in tail) / len(tail)

    def ok(i):
        return (math.hypot(*vxy[i]) < RECOVERY_SPEED and
                math.hypot(xy[i][0] - sx, xy[i][1] - sy) < RECOVERY_DISTANCE)

    if not ok(len(t) - 1):
        return None
    first = len(t) - 1
    while first > hit and ok(first - 1):
        first -= 1
    return max(0.0, t[first] - t[hit])


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def as_bool(v):
    return str(v).strip().lower() in ("1", "true")


def run_metrics(run_dir):
    gt = read_csv(os.path.join(run_dir, "stork_ground_truth.csv"))
    reports = read_csv(os.path.join(run_dir, "stork_disturbance_report.csv"))
    done = [r for r in reports if r["state"] in ("DISTURBANCE_DONE", "2")]
    m = {"ticks": len(gt), "survived": None, "impulse": None, "failure": "no report",
         "max_excursion": None, "recovery": None}
    if done:
        r = done[-1]
        m["survived"] = as_bool(r["survived"])
        m["impulse"] = float(r["impulse_norm"])
        m["failure"] = r["failure"].replace("FAILURE_", "").lower()
    if gt:
        t = [int(row["header.stamp_ns"]) * 1e-9 for row in gt]
        exc = [float(row["com_excursion"]) for row in gt]
        hit = next((i for i, e in enumerate(exc) if e > 0.0), None)
        if hit is not None:
            m["max_excursion"] = max(exc[hit:])
            if as_bool(gt[-1]["alive"]):
                xy = [(float(r["com_position.x"]), float(r["com_position.y"])) for r in gt]
                vxy = [(float(r["com_velocity.x"]), float(r["com_velocity.y"])) for r in gt]
                m["recovery"] = recovery_time(t, xy, vxy, hit)
        if m["survived"] is None:
            m["survived"] = as_bool(gt[-1]["alive"])
            m["failure"] = gt[-1]["failure"].replace("FAILURE_", "").lower() + " (no DONE report)"
    return m, gt


def fmt(v, spec, none="-"):
    return none if v is None else format(v, spec)


def plot(out_dir, runs, hit_at):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("demo_report: matplotlib missing, no plots", file=sys.stderr)
        return []
    made = []
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for name, (_, gt) in runs.items():
        if not gt:
            continue
        t = [int(r["header.stamp_ns"]) * 1e-9 for r in gt]
        for ax, key in zip(axes, ("com_position.x", "com_position.y", "com_position.z")):
            ax.plot(t, [float(r[key]) for r in gt], label=name, linewidth=1)
            ax.set_ylabel(key.replace("com_position.", "CoM ") + " [m]")
    for ax in axes:
        ax.axvline(hit_at, color="grey", linestyle=":", linewidth=1)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("simulation time [s] (dotted: ball released)")
    fig.suptitle("CoM position, frontal ball (cf. paper Figs. 4 and 5)")
    fig.tight_layout()
    path = os.path.join(out_dir, "com_position.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    made.append(path)

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for name, (_, gt) in runs.items():
        if not gt:
            continue
        t = [int(r["header.stamp_ns"]) * 1e-9 for r in gt]
        axes[0].plot(t, [float(r["centroidal_angular_momentum.y"]) for r in gt], label=name, linewidth=1)
        axes[1].plot(t, [float(r["torso_tilt"]) for r in gt], label=name, linewidth=1)
    axes[0].set_ylabel("pitch angular momentum [kg m^2/s]")
    axes[1].set_ylabel("torso tilt [rad]")
    axes[1].set_xlabel("simulation time [s]")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = os.path.join(out_dir, "angular_momentum.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    made.append(path)
    return made


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("dir", help="demo output folder (contains <run>.csv/ folders)")
    ap.add_argument("--hit-at", type=float, default=6.0, help="ball release time [s]")
    args = ap.parse_args()
    runs = {}
    for entry in sorted(os.listdir(args.dir)):
        path = os.path.join(args.dir, entry)
        if entry.endswith(".csv") and os.path.isdir(path):
            runs[entry[:-4]] = run_metrics(path)
    if not runs:
        sys.exit(f"demo_report: no exported runs in {args.dir}")
    header = "| run | survived | failure | impulse [N s] | max CoM excursion [m] | recovery time [s] |"
    lines = [header, "|---|---|---|---|---|---|"]
    for name, (m, _) in runs.items():
        survived = "-" if m["survived"] is None else ("yes" if m["survived"] else "no")
        failure = "" if m["survived"] else m["failure"]
        recovery = fmt(m["recovery"], ".2f", none="not settled" if (m["survived"] and m["max_excursion"]) else "-")
        lines.append(f"| {name} | {survived} | {failure} | {fmt(m['impulse'], '.2f')} | "
                     f"{fmt(m['max_excursion'], '.3f')} | {recovery} |")
    table = "\n".join(lines)
    print(table)
    plots = plot(args.dir, runs, args.hit_at)
    with open(os.path.join(args.dir, "report.md"), "w") as f:
        f.write("# Stork demo: frontal ball under both schemes\n\n")
        f.write("Every process ran over DDS in lockstep; each run stands on one foot, then a ball "
                f"is released at t = {args.hit_at:g} s. Recovery time: from the ball contact until, "
                f"for the rest of the run, the horizontal CoM speed stays below {RECOVERY_SPEED:g} "
                f"m/s and the CoM within {RECOVERY_DISTANCE * 1000:g} mm of where it settles (its "
                f"mean over the last {SETTLE_WINDOW:g} s); '-' for a failed run. Recordings (MCAP) "
                "and CSV exports are beside this file.\n\n")
        f.write(table + "\n\n")
        for p in plots:
            f.write(f"![{os.path.basename(p)}]({os.path.basename(p)})\n\n")


if __name__ == "__main__":
    main()
