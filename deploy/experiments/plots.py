"""Figures of the experiments (Debian's python3-matplotlib, Agg backend)."""
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import exp_common as ec  # noqa: E402

COLS = ["t", "com_x", "com_y", "com_z", "swing_x", "swing_y", "swing_z", "swing_ref_x",
        "swing_ref_y", "swing_ref_z", "L_x", "L_y", "L_z", "mpc_us", "phase"]
STYLE = {"tpmpc": dict(color="tab:blue", label="TP-MPC + WBC"),
         "wbc-only": dict(color="tab:red", label="WBC-only")}


def _window(tr, t0, t1):
    idx = [i for i, t in enumerate(tr["t"]) if t0 <= t <= t1]
    return {k: [v[i] for i in idx] for k, v in tr.items()}


def paper_figures(out, fixed, fixed_res, hit_time, window):
    """Figs. 4-7, 9-17, 11, 19 of the paper from the per-tick traces. Returns [(file, caption)]."""
    traces = {}
    for (s, d, m), (rec, csv) in zip(fixed, fixed_res):
        if os.path.exists(csv):
            traces[(s, d, m)] = (_window(ec.read_csv(csv, COLS), hit_time, hit_time + window), rec)
    figs = []
    numbers = {("front", 9.0): (4, 6, 9), ("front", 11.0): (5, 7, 10),
               ("side", 2.7): (12, 14, 16), ("side", 3.2): (13, 15, 17)}
    for (d, m), (f_com, f_sw, f_L) in numbers.items():
        runs = [(s, traces[(s, d, m)]) for s in ("tpmpc", "wbc-only") if (s, d, m) in traces]
        if not runs:
            continue
        hit = "frontal" if d == "front" else "side"
        # CoM position.
        fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
        for s, (tr, rec) in runs:
            for a, c in zip(ax, "xyz"):
                a.plot(tr["t"], tr["com_" + c], **STYLE[s])
        for a, c in zip(ax, "xyz"):
            a.set_ylabel(f"CoM {c} [m]")
            a.grid(True, alpha=0.3)
        _mark(ax, runs)
        ax[0].legend(fontsize=8)
        ax[-1].set_xlabel("t [s]")
        cap = f"Fig. {f_com}: CoM position under the {hit} impact of a {m:g} kg ball"
        fig.suptitle(cap, fontsize=10)
        figs.append(_save(fig, out, f"fig{f_com:02d}_com_{d}_{m:g}kg.png", cap))
        # Swing foot actual vs reference.
        fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
        for s, (tr, rec) in runs:
            for a, c in zip(ax, "xyz"):
                a.plot(tr["t"], tr["swing_" + c], **STYLE[s])
                a.plot(tr["t"], tr["swing_ref_" + c], linestyle="--", color=STYLE[s]["color"],
                       label=STYLE[s]["label"] + " reference")
        for a, c in zip(ax, "xyz"):
            a.set_ylabel(f"swing foot {c} [m]")
            a.grid(True, alpha=0.3)
        _mark(ax, runs)
        ax[0].legend(fontsize=7)
        ax[-1].set_xlabel("t [s]")
        cap = f"Fig. {f_sw}: swing-foot position (solid) and WBC reference (dashed), {hit} impact, {m:g} kg"
        fig.suptitle(cap, fontsize=9)
        figs.append(_save(fig, out, f"fig{f_sw:02d}_swing_{d}_{m:g}kg.png", cap))
        # Centroidal angular momentum: pitch (about y) for frontal, roll (about x) for side hits.
        comp, name = ("L_y", "pitch") if d == "front" else ("L_x", "roll")
        fig, a = plt.subplots(1, 1, figsize=(7, 3.5))
        for s, (tr, rec) in runs:
            a.plot(tr["t"], tr[comp], **STYLE[s])
        a.set_ylabel(f"centroidal {name} ang. momentum [kg m^2/s]")
        a.set_xlabel("t [s]")
        a.grid(True, alpha=0.3)
        _mark([a], runs)
        a.legend(fontsize=8)
        cap = f"Fig. {f_L}: centroidal {name} angular momentum, {hit} impact, {m:g} kg"
        fig.suptitle(cap, fontsize=10)
        figs.append(_save(fig, out, f"fig{f_L:02d}_angmom_{d}_{m:g}kg.png", cap))
    # TP-MPC computation time histograms (Fig. 11 frontal, Fig. 19 side), whole hold phase.
    for d, num in (("front", 11), ("side", 19)):
        masses = sorted(m for (s, dd, m) in traces if dd == d and s == "tpmpc")
        if not masses:
            continue
        fig, axs = plt.subplots(1, len(masses), figsize=(4 * len(masses), 3.5), squeeze=False)
        for a, m, lab in zip(axs[0], masses, "abcd"):
            csv = [c for (s, dd, mm), (r, c) in zip(fixed, fixed_res) if s == "tpmpc" and dd == d and mm == m][0]
            us = sorted(u for u in ec.read_csv(csv, ["mpc_us"])["mpc_us"] if u > 0)
            # Wall-clock times on a shared machine: a few preempted solves (10-30 ms) would squash
            # the histogram, so it spans [0, max(1000 us, p99)] and says how many lie beyond.
            hi = max(1000.0, us[int(0.99 * (len(us) - 1))]) if us else 1000.0
            beyond = sum(1 for u in us if u > hi)
            a.hist([u for u in us if u <= hi], bins=50, range=(0, hi), color="tab:blue")
            a.set_xlabel("TP-MPC solve time [us]")
            a.set_ylabel("ticks")
            mean = sum(us) / len(us) if us else 0.0
            a.set_title(f"({lab}) {m:g} kg, n = {len(us)}, mean {mean:.0f} us, "
                        f"{beyond} > {hi:.0f} us (max {us[-1] if us else 0:.0f})", fontsize=8)
        cap = f"Fig. {num}: TP-MPC computation time, {'frontal' if d == 'front' else 'side'} impact"
        fig.suptitle(cap, fontsize=10)
        fig.tight_layout()
        figs.append(_save(fig, out, f"fig{num:02d}_mpc_time_{d}.png", cap))
    return figs


def _mark(axes, runs):
    for s, (tr, rec) in runs:
        for a in axes:
            if rec.get("contact_time_s") is not None:
                a.axvline(rec["contact_time_s"], color="gray", linestyle=":", linewidth=0.8)
            if not rec["survived"] and rec.get("failure_time_s") is not None:
                a.axvline(rec["failure_time_s"], color=STYLE[s]["color"], linestyle="-.", linewidth=0.8)


def _save(fig, out, name, cap):
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name, cap


def survival_map(out, direction, runs, bound_Ns, forces, durations, static_N=None):
    """Force x duration survival map per scheme, with the capture-point bound F T = J_max (and the
    static-lean force bound F = m g d / z_CoM, if given)."""
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for a, s in zip(axs, ("tpmpc", "wbc-only")):
        for r in runs:
            if r["scheme"] != s or r["direction"] != direction:
                continue
            p = r["push"]
            ok = r["survived"]
            a.scatter(p["duration_s"], p["force_N"], marker="o" if ok else "x", s=60,
                      color="tab:green" if ok else "tab:red")
            a.annotate(f"{r['impulse_Ns']:.1f}" if r["impulse_Ns"] is not None else "?",
                       (p["duration_s"], p["force_N"]), fontsize=6, xytext=(4, 4), textcoords="offset points")
        if bound_Ns:
            ts = [min(durations) * 0.8 + i * (max(durations) * 1.2 - min(durations) * 0.8) / 100 for i in range(101)]
            a.plot(ts, [bound_Ns / t for t in ts], "k--",
                   label=f"capture-point bound F T = {bound_Ns:.1f} N s")
            if static_N:
                a.axhline(static_N, color="gray", linestyle=":",
                          label=f"static lean bound F = m g d / z = {static_N:.0f} N")
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xlim(min(durations) * 0.75, max(durations) * 1.35)
        a.set_ylim(min(forces) * 0.7, max(forces) * 1.4)
        a.set_xticks(durations)
        a.set_xticklabels([f"{t:g}" for t in durations])
        a.set_xticks([], minor=True)
        a.set_yticks(forces)
        a.set_yticklabels([f"{f:g}" for f in forces])
        a.set_yticks([], minor=True)
        a.set_xlabel("push duration [s]")
        a.set_title(f"{STYLE[s]['label']}: o survived, x failed", fontsize=9)
        a.grid(True, which="both", alpha=0.3)
    axs[0].set_ylabel("push force [N]")
    handles, labels = axs[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8)
    cap = f"Push survival map, {'frontal' if direction == 'front' else 'side'} push on the torso (labels: impulse [N s])"
    fig.suptitle(cap, fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return _save(fig, out, f"push_survival_{direction}.png", cap)
