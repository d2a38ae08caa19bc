"""Shared machinery of `deploy/stork experiment NAME` (docs/experiments.md).

Runs in-process loops (build/bin/stork-loop, balls and pushes) as subprocesses on a small
worker pool, shows progress (runs done / total, elapsed, estimated time left), and turns each run's
JSON summary into one object of summary.json's `runs` list.
"""
import json
import math
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("STORK_BUILD_DIR", os.path.join(ROOT, "build"))
BIN = os.path.join(BUILD, "bin")
CONFIG = os.path.join(ROOT, "deploy", "config")
WORKERS = int(os.environ.get("STORK_EXP_WORKERS", "2"))
ESTIMATOR = os.environ.get("STORK_EXP_ESTIMATOR", "perfect")

# Robot and ball geometry for the capture-point bound (DESIGN.md, deploy/config/wbc.yaml).
G = 9.81
ROBOT_MASS = 45.0
SOLE_LENGTH = 0.22
SOLE_WIDTH = 0.10


class Progress:
    """Thread-safe 'runs done / total, elapsed, time left' line on stderr."""

    def __init__(self, total, name):
        self.total, self.done, self.name = total, 0, name
        self.t0 = time.monotonic()
        self.lock = threading.Lock()
        self.show("started")

    def show(self, last):
        el = time.monotonic() - self.t0
        if self.done:
            left = el / self.done * (self.total - self.done)
            eta = f"~{left:5.0f} s left"
        else:
            eta = "time left unknown"
        sys.stderr.write(f"[{self.name}] {self.done:3d}/{self.total} runs, {el:6.0f} s elapsed, "
                         f"{eta}  ({last})\n")
        sys.stderr.flush()

    def tick(self, last):
        with self.lock:
            self.done += 1
            self.show(last)

    def add(self, n):
        with self.lock:
            self.total += n


def run_json(cmd, json_path, progress, label):
    """Runs one in-process loop; returns its JSON summary (dict) with 'wall_cmd_s' added."""
    if os.path.exists(json_path):  # never read a previous run's summary
        os.remove(json_path)
    t0 = time.monotonic()
    p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    if p.returncode not in (0, 3) or not os.path.exists(json_path):
        # Recorded as a failed run (failure "run_error"), never as a survival; the sweep goes on.
        progress.tick(f"{label}: ERROR rc={p.returncode}")
        sys.stderr.write(f"{' '.join(cmd)} failed (rc {p.returncode}): {p.stderr[-1000:]}\n")
        return {"survived": False, "failure": f"run_error (exit {p.returncode}): {p.stderr.strip()[-200:]}",
                "impulse": None, "max_com_excursion": None, "recovery_time": -1.0, "wall_cmd_s": wall,
                "mpc_us_p50": None, "mpc_us_p99": None, "mpc_us_max": None,
                "wbc_us_p50": None, "wbc_us_p99": None, "wbc_us_max": None}
    with open(json_path) as f:
        s = json.load(f)
    s["wall_cmd_s"] = wall
    progress.tick(f"{label}: {'survived' if s['survived'] else 'failed ' + s['failure']}, "
                  f"{s.get('impulse', 0):.2f} N s, {wall:.0f} s")
    return s


def loop_cmd(scheme, direction, mass, hit_time, duration, json_path, csv_path=None):
    cmd = [os.path.join(BIN, "stork-loop"), "--scheme", scheme, "--estimator", ESTIMATOR,
           "--ball-mass", f"{mass:.6g}", "--from", direction, "--hit-time", str(hit_time),
           "--duration", str(duration), "--config-dir", CONFIG, "--json", json_path]
    if csv_path:
        cmd += ["--csv", csv_path]
    return cmd


def push_cmd(scheme, direction, force, push_duration, push_time, duration, json_path):
    return [os.path.join(BIN, "stork-loop"), "--scheme", scheme, "--estimator", ESTIMATOR,
            "--from", direction, "--push-force", f"{force:.6g}", "--push-duration", f"{push_duration:.6g}",
            "--push-time", str(push_time), "--duration", str(duration), "--config-dir", CONFIG,
            "--json", json_path]


def run_record(s, scheme, direction, ball_mass=None, push=None):
    """One object of summary.json's `runs` (schema in docs/experiments.md)."""
    def num(v):
        return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v
    r = {"scheme": scheme, "direction": direction}
    if ball_mass is not None:
        r["ball_mass_kg"] = ball_mass
    if push is not None:
        r["push"] = push
    rec = s.get("recovery_time", -1.0)
    r.update({
        "impulse_Ns": num(s.get("impulse")),
        "survived": bool(s["survived"]),
        "failure_reason": s["failure"],
        "failure_time_s": s.get("failure_time") if s.get("failure_time", -1) >= 0 else None,
        "contact_time_s": s.get("contact_time") if s.get("contact_time", -1) >= 0 else None,
        "max_com_excursion_m": num(s.get("max_com_excursion")),
        "recovery_time_s": rec if (rec is not None and rec >= 0 and s["survived"]) else None,
        "mpc_solve_us": (timing(s, "mpc") if scheme == "tpmpc" else None),
        "wbc_solve_us": timing(s, "wbc"),
        "one_foot_time_s": s.get("one_foot_time") if s.get("one_foot_time", -1) >= 0 else None,
        "simulated_s": s.get("simulated_s"),
        "wall_s": s.get("wall_cmd_s"),
    })
    return r


def timing(s, which):
    """{p50, p99, max} [us]; a value outside [0, 1e7] us (e.g. an uninitialised field) becomes null."""
    out = {}
    for k in ("p50", "p99", "max"):
        v = s.get(f"{which}_us_{k}")
        out[k] = v if isinstance(v, (int, float)) and math.isfinite(v) and 0 <= v <= 1e7 else None
    return out


def pool():
    return ThreadPoolExecutor(max_workers=WORKERS)


def capture_point_bound(com, sole_centre, direction):
    """Ankle-only (point-foot LIP) bound: v_max = omega d, omega = sqrt(g / z_CoM), impulse m v_max.

    com: pre-hit CoM [x, y, z]; sole_centre: stance sole centre [x, y]; direction: front (the
    robot is pushed towards -x, so d reaches the heel edge) or side (pushed towards -y)."""
    omega = math.sqrt(G / com[2])
    if direction == "front":
        d = com[0] - (sole_centre[0] - SOLE_LENGTH / 2)
    else:
        d = com[1] - (sole_centre[1] - SOLE_WIDTH / 2)
    v_max = omega * max(d, 0.0)
    return {"omega_per_s": omega, "d_m": d, "z_com_m": com[2], "v_max_mps": v_max,
            "impulse_bound_Ns": ROBOT_MASS * v_max}


def read_csv(path, columns):
    """Reads the named columns of a stork-loop --csv trace into lists of floats."""
    out = {c: [] for c in columns}
    with open(path) as f:
        header = f.readline().strip().split(",")
        idx = {c: header.index(c) for c in columns}
        for line in f:
            parts = line.rstrip("\n").split(",")
            if len(parts) < len(header):
                break
            for c in columns:
                out[c].append(float(parts[idx[c]]))
    return out


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=2)
        f.write("\n")
