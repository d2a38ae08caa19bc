#!/usr/bin/env python3
"""`deploy/stork experiment paper`: section 4 of the paper (docs/experiments.md).

Frontal (9, 11 kg) and side (2.7, 3.2 kg) ball impacts under both schemes with per-tick traces,
a bounded bisection of the largest survived mass per scheme and direction, figures like the
paper's (Figs. 4-7, 9-17, 11, 19), summary.json and report.md. Results go to results/paper/ (or
$STORK_RESULTS_DIR/paper)."""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exp_common as ec  # noqa: E402

SCHEMES = ["tpmpc", "wbc-only"]
PAPER_MASSES = {"front": [9.0, 11.0], "side": [2.7, 3.2]}
# Paper's outcomes (section 4.2): both schemes survive the smaller mass; only TP-MPC the larger.
PAPER_SURVIVES = {("tpmpc", 9.0): True, ("wbc-only", 9.0): True, ("tpmpc", 11.0): True,
                  ("wbc-only", 11.0): False, ("tpmpc", 2.7): True, ("wbc-only", 2.7): True,
                  ("tpmpc", 3.2): True, ("wbc-only", 3.2): False}
HIT_TIME = float(os.environ.get("STORK_EXP_HIT_TIME", "4.0"))      # ball release [s]; contact ~0.5 s later; the hold starts ~3.0 s
DURATION = float(os.environ.get("STORK_EXP_DURATION", "8.1"))     # contact + 3 s recovery window + margin
BISECT_STEPS = int(os.environ.get("STORK_EXP_BISECT_STEPS", "7"))
BISECT_RANGE = {"front": (3.0, 7.0), "side": (0.25, 3.0)}  # [kg]; 7 steps: 0.031 kg and 0.021 kg resolution
# docs/wbc.md's stork-loop bisection results (perfect state), for comparison in the report.
REFERENCE_LIMITS = {("tpmpc", "front"): 6.00, ("wbc-only", "front"): 5.77,
                    ("tpmpc", "side"): 2.29, ("wbc-only", "side"): 2.21}
FIG_WINDOW = 2.5  # seconds of trace shown from the release


def main():
    out = os.path.join(os.environ.get("STORK_RESULTS_DIR", os.path.join(ec.ROOT, "results")), "paper")
    runs_dir = os.path.join(out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    t_start = time.monotonic()
    load_start = os.getloadavg()
    fixed = [(s, d, m) for d in ("front", "side") for m in PAPER_MASSES[d] for s in SCHEMES]
    bisections = [(s, d) for s in SCHEMES for d in ("front", "side")]
    progress = ec.Progress(len(fixed) + len(bisections) * BISECT_STEPS, "paper")

    def fixed_run(s, d, m):
        tag = f"{s}_{d}_{m:g}kg"
        j, c = os.path.join(runs_dir, tag + ".json"), os.path.join(runs_dir, tag + ".csv")
        res = ec.run_json(ec.loop_cmd(s, d, m, HIT_TIME, DURATION, j, c), j, progress, tag)
        return ec.run_record(res, s, d, ball_mass=m), c

    def bisect(s, d):
        lo, hi = BISECT_RANGE[d]
        best, best_impulse, steps = None, None, []
        for i in range(BISECT_STEPS):
            m = round(0.5 * (lo + hi), 4)
            tag = f"bisect_{s}_{d}_{i}_{m:g}kg"
            j = os.path.join(runs_dir, tag + ".json")
            res = ec.run_json(ec.loop_cmd(s, d, m, HIT_TIME, DURATION, j), j, progress, tag)
            rec = ec.run_record(res, s, d, ball_mass=m)
            rec["bisection_step"] = i
            steps.append(rec)
            if rec["survived"]:
                lo, best, best_impulse = m, m, rec["impulse_Ns"]
            else:
                hi = m
        return {"scheme": s, "direction": d, "max_survivable_mass_kg": best,
                "max_survivable_impulse_Ns": best_impulse,
                "bracket_kg": [lo, hi], "range_kg": list(BISECT_RANGE[d]), "steps": BISECT_STEPS,
                "note": None if best is not None else
                f"no mass in the bisection survived: the limit is below {hi:g} kg (or the stance fails)"}, steps

    with ec.pool() as ex:
        fut_fixed = [ex.submit(fixed_run, *a) for a in fixed]
        fut_bis = [ex.submit(bisect, *a) for a in bisections]
        fixed_res = [f.result() for f in fut_fixed]
        bis_res = [f.result() for f in fut_bis]
    runs = [r for r, _ in fixed_res] + [st for _, steps in bis_res for st in steps]
    limits = [lim for lim, _ in bis_res]
    wall = time.monotonic() - t_start

    # Capture-point bound of an ankle-only strategy, from the pre-contact state of each trace.
    bounds = {}
    for (r, csv), (s, d, m) in zip(fixed_res, fixed):
        b = pre_hit_bound(csv, d, r)
        if b and d not in bounds:
            bounds[d] = b
    summary = {"experiment": "paper", "estimator": ec.ESTIMATOR, "hit_time_s": HIT_TIME,
               "duration_s": DURATION, "wall_s": wall, "workers": ec.WORKERS,
               "load_average": {"start": list(load_start), "end": list(os.getloadavg())},
               "capture_point_bound": bounds, "runs": runs, "limits": limits}
    ec.write_json(os.path.join(out, "summary.json"), summary)
    figures = []
    try:
        import plots
        figures = plots.paper_figures(out, fixed, fixed_res, HIT_TIME, FIG_WINDOW)
    except Exception as e:  # keep the numbers even if plotting breaks
        sys.stderr.write(f"paper: plotting failed: {e}\n")
    write_report(out, summary, figures)
    sys.stderr.write(f"paper: {len(runs)} runs in {wall:.0f} s; wrote {out}/summary.json, report.md\n")
    print(os.path.join(out, "report.md"))


def pre_hit_bound(csv, direction, rec):
    if not os.path.exists(csv):
        return None
    tr = ec.read_csv(csv, ["t", "com_x", "com_y", "com_z", "com_ref_x", "com_ref_y"])
    t_c = rec.get("contact_time_s") or (HIT_TIME + 0.5)
    idx = [i for i, t in enumerate(tr["t"]) if t_c - 0.05 <= t < t_c]
    if not idx:
        return None
    i = idx[-1]
    com = [tr["com_x"][i], tr["com_y"][i], tr["com_z"][i]]
    b = ec.capture_point_bound(com, [tr["com_ref_x"][i], tr["com_ref_y"][i]], direction)
    b["from_run"] = f"{rec['scheme']} {direction} {rec['ball_mass_kg']:g} kg, t = {tr['t'][i]:.3f} s"
    return b


def fmt(v, f="{:.2f}"):
    return "-" if v is None else f.format(v)


def write_report(out, summary, figures):
    L = []
    L.append("# Paper section 4 reproduction (ball impacts)\n")
    L.append(f"Generated by `deploy/stork experiment paper` in {summary['wall_s']:.0f} s wall time "
             f"({summary['workers']} workers). In-process loop (`stork-loop`), estimator "
             f"`{summary['estimator']}`, ball released at t = {summary['hit_time_s']} s (contact "
             f"about 0.5 s later), runs of {summary['duration_s']} s (the simulator's verdict needs "
             "the 3 s recovery window after contact).\n")
    la = summary.get("load_average")
    if la:
        L.append(f"Load average (1/5/15 min) at the start {'/'.join(f'{x:.1f}' for x in la['start'])}, at the "
                 f"end {'/'.join(f'{x:.1f}' for x in la['end'])} (2 cores). Solve times are wall-clock "
                 "times inside each process: on a loaded machine p99 and max include preemption.\n")
    L.append("## Paper masses\n")
    L.append("| scheme | direction | mass [kg] | paper | Stork | failure | impulse [N s] | max CoM excursion [m] | recovery [s] | MPC p50/p99/max [us] | WBC p50/p99/max [us] |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in summary["runs"]:
        if "bisection_step" in r:
            continue
        paper = PAPER_SURVIVES.get((r["scheme"], r["ball_mass_kg"]))
        mpc = r["mpc_solve_us"]
        mpc_s = "-" if not mpc else "/".join(fmt(mpc[k], "{:.0f}") for k in ("p50", "p99", "max"))
        w = "/".join(fmt(r["wbc_solve_us"][k], "{:.0f}") for k in ("p50", "p99", "max"))
        L.append(f"| {r['scheme']} | {r['direction']} | {r['ball_mass_kg']:g} | "
                 f"{'survives' if paper else 'falls'} | {'survived' if r['survived'] else 'FAILED'} | "
                 f"{r['failure_reason']} | {fmt(r['impulse_Ns'])} | {fmt(r['max_com_excursion_m'], '{:.3f}')} | "
                 f"{fmt(r['recovery_time_s'])} | {mpc_s} | {w} |")
    L.append("\nPaper: TP-MPC computation mostly under 500 us, mean about 200 us, max 961 us (section 4.3).\n")
    L.append("## Largest survived mass (bisection)\n")
    L.append("| scheme | direction | range [kg] | steps | largest survived [kg] | its impulse [N s] | bracket [kg] | paper |")
    L.append("|---|---|---|---|---|---|---|---|")
    paper_lim = {("tpmpc", "front"): ">= 11", ("wbc-only", "front"): "9 <= m < 11",
                 ("tpmpc", "side"): ">= 3.2", ("wbc-only", "side"): "2.7 <= m < 3.2"}
    for lim in summary["limits"]:
        L.append(f"| {lim['scheme']} | {lim['direction']} | {lim['range_kg'][0]:g}-{lim['range_kg'][1]:g} | "
                 f"{lim['steps']} | {fmt(lim['max_survivable_mass_kg'], '{:.3f}')} | "
                 f"{fmt(lim['max_survivable_impulse_Ns'])} | {lim['bracket_kg'][0]:.3f}-{lim['bracket_kg'][1]:.3f} | "
                 f"{paper_lim[(lim['scheme'], lim['direction'])]} |")
    L.append("\nThe bisection assumes survival is monotonic in the mass; each step is one full run.\n")
    L.append("In-process limits of docs/wbc.md \"Ball limits, session 5\" (`stork-loop --bisect-*`, "
             "tolerance 0.05 kg front, 0.03 kg side, perfect state): front "
             + ", ".join(f"{s} {REFERENCE_LIMITS[(s, 'front')]:.2f} kg" for s in SCHEMES) + "; side "
             + ", ".join(f"{s} {REFERENCE_LIMITS[(s, 'side')]:.2f} kg" for s in SCHEMES) + ".\n")
    L.append("## Capture-point bound of an ankle-only strategy\n")
    L.append("v_max = omega d, omega = sqrt(g / z_CoM), d = horizontal distance from the CoM projection to "
             "the stance sole's edge in the direction the hit pushes the robot (heel edge for a frontal "
             "hit, the -y edge for a side hit; sole 0.22 m x 0.10 m, centred where the stand planner "
             "puts the CoM target); impulse bound = m v_max with m = 45 kg. It treats the robot as a "
             "point-foot linear inverted pendulum that may only use its ankle torque (CoP at the edge), "
             "ignores that the hit is 0.8 m high (above the CoM, so it also adds angular momentum), and "
             "that the ball stays in contact for a finite time.\n")
    L.append("| direction | z_CoM [m] | d [m] | omega [1/s] | v_max [m/s] | impulse bound [N s] | taken from |")
    L.append("|---|---|---|---|---|---|---|")
    for d, b in sorted(summary["capture_point_bound"].items()):
        L.append(f"| {d} | {b['z_com_m']:.3f} | {b['d_m']:.3f} | {b['omega_per_s']:.2f} | "
                 f"{b['v_max_mps']:.3f} | {b['impulse_bound_Ns']:.2f} | {b['from_run']} |")
    if not summary["capture_point_bound"]:
        L.append("| - | - | - | - | - | - | no trace reached the ball contact |")
    L.append("\n## Figures\n")
    for f, cap in figures:
        L.append(f"![{cap}]({f})\n\n*{cap}*\n")
    L.append("## Discussion\n")
    L.append(discussion(summary))
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(L) + "\n")


def describe_failure(r):
    at = "" if r["failure_time_s"] is None else f" at {r['failure_time_s']:.2f} s"
    return f"{r['scheme']} {r['direction']} {r['ball_mass_kg']:g} kg ({r['failure_reason']}{at})"


def discussion(summary):
    runs = [r for r in summary["runs"] if "bisection_step" not in r]
    fails = [r for r in runs if not r["survived"]]
    pre = [r for r in fails if r["contact_time_s"] is None or
           (r["failure_time_s"] is not None and r["contact_time_s"] is not None and r["failure_time_s"] < r["contact_time_s"])]
    text = []
    agree = sum(1 for r in runs if PAPER_SURVIVES.get((r["scheme"], r["ball_mass_kg"])) == r["survived"])
    text.append(f"- {agree} of {len(runs)} paper-mass runs have the paper's outcome.")
    if pre:
        text.append(f"- {len(pre)} run(s) failed before (or without) the ball contact: "
                    + ", ".join(describe_failure(r) for r in pre)
                    + ". These say nothing about impact robustness: the one-foot stance itself does not hold "
                      "yet (the WBC is being tuned, docs/wbc.md), and the numbers must be re-run after that lands.")
    lims = {(l["scheme"], l["direction"]): l for l in summary["limits"]}
    for d in ("front", "side"):
        a, b = lims.get(("tpmpc", d)), lims.get(("wbc-only", d))
        if a and b:
            ma, mb = a["max_survivable_mass_kg"], b["max_survivable_mass_kg"]
            verdict = ("as in the paper, TP-MPC survives more" if ma is not None and (mb is None or ma > mb)
                       else "unlike the paper, TP-MPC does not survive more than WBC-only")
            text.append(f"- {d}: largest survived mass TP-MPC {fmt(ma, '{:.2f}')} kg vs "
                        f"WBC-only {fmt(mb, '{:.2f}')} kg: {verdict} "
                        f"(earlier: {REFERENCE_LIMITS[('tpmpc', d)]:.2f} vs {REFERENCE_LIMITS[('wbc-only', d)]:.2f} kg; "
                        "paper: TP-MPC survives 11 kg front / 3.2 kg side, WBC-only does not).")
    for d, bnd in sorted(summary["capture_point_bound"].items()):
        imp = [r["impulse_Ns"] for r in summary["runs"] if r["direction"] == d and r["survived"] and r["impulse_Ns"]]
        if imp:
            above = max(imp) > bnd["impulse_bound_Ns"]
            text.append(f"- {d}: the largest survived impulse is {max(imp):.2f} N s against an ankle-only "
                        f"bound of {bnd['impulse_bound_Ns']:.2f} N s: "
                        + ("above it, so more than the ankle strategy (hip / swing leg, angular momentum) is used."
                           if above else "below it: the controller does not yet reach what an ankle-only strategy allows."))
    text.append("- The traces are the simulator's ground truth (CoM, centroidal angular momentum about the CoM "
                "in W); the swing-foot reference is what the WBC tracked (the TP-MPC plan sampled at the WBC's "
                "lookahead, or the constant hold reference under WBC-only).")
    return "\n".join(text) + "\n"


if __name__ == "__main__":
    main()
