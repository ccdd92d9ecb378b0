#!/usr/bin/env python3
"""`loopbook simulate docs/models/hexamotor-friction.toml` against the same simulation written
with scipy's solve_ivp, whole process against whole process, in one run.

The Python side is what a student would write to get the same answer: the motor's current,
speed and angle and the measurement filter as states, the firmware's PI (docs/pid.md) updated
every 1 ms with its output rounded to 8-bit PWM and held, and the friction's stick-slip as
modes switched by solve_ivp's terminal events, with RK45 at the model file's tolerances
(rtol 1e-6, atol 1e-9). Both print every signal; the speeds are compared sample by sample.

    bench/simulate_vs_scipy.sh          (builds the CLI in release, then runs this)
"""

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "docs" / "models" / "hexamotor-friction.toml"

PY = r'''
import json, math, sys
import numpy as np
from scipy.integrate import solve_ivp
R, L, Ke, J = 4.0, 0.002, 0.4132, 0.003011
Tc, Ts_ = Ke * 0.28 / R, Ke * 0.32 / R
dt, t_final = 0.001, 10.0
kp, ki, umax = 0.5, 12.0, 12.0
step = 12.0 / 255.0
def ref(t):
    if t < 0.5: return 0.0
    return 15.0 if ((t - 0.5) % 2.0) < 1.0 else 0.0
def rhs(t, x, v, mode):
    i, w, th, y = x
    di = (v - R * i - Ke * w) / L
    torque = Ke * i
    if mode == 0: dw = 0.0
    elif mode > 0: dw = (torque - Tc) / J
    else: dw = (torque + Tc) / J
    return [di, dw, w, (w - y) / 0.05]
def ev_stop(t, x, v, mode): return x[1]
ev_stop.terminal = True
def ev_break(t, x, v, mode): return abs(Ke * x[0]) - Ts_
ev_break.terminal = True
ev_break.direction = 1
x = np.zeros(4); mode = 0; integ = 0.0; prev = None
n = int(round(t_final / dt))
out = {"t": [], "w": [], "v": []}
for k in range(n + 1):
    t = k * dt
    # the PI of docs/pid.md on the filtered speed
    e = ref(t) - x[3]
    p = kp * e
    vv = p + integ
    u = min(max(vv, -umax), umax)
    if not ((vv > umax and ki * e > 0) or (vv < -umax and ki * e < 0)):
        integ = integ + ki * dt * e
    integ = min(max(integ, -umax), umax)
    v = max(min(round(u / step) * step, 12.0), -12.0)
    out["t"].append(t); out["w"].append(float(x[1])); out["v"].append(v)
    if k == n: break
    t0, t1 = t, (k + 1) * dt
    while t0 < t1 - 1e-15:
        if mode == 0:
            evs = [ev_break]
        else:
            ev_stop.direction = -1 if mode > 0 else 1
            evs = [ev_stop]
        sol = solve_ivp(rhs, (t0, t1), x, method="RK45", rtol=1e-6, atol=1e-9, args=(v, mode), events=evs)
        x = sol.y[:, -1].copy()
        if sol.status == 1:
            t0 = sol.t[-1]
            torque = Ke * x[0]
            if mode == 0:
                mode = 1 if torque > 0 else -1
            else:
                mode = (1 if torque > 0 else -1) if abs(torque) > Ts_ else 0
            x[1] = 0.0
        else:
            t0 = t1
json.dump(out, sys.stdout)
'''


def run(cmd, **kw):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, check=True, **kw)
    return time.perf_counter() - t0, p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--target-dir", default=str(ROOT / "target"))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    cli = Path(a.target_dir) / "release" / "loopbook"
    rust_t, rust_out = min(run([str(cli), "simulate", str(MODEL)]) for _ in range(a.repeat))
    py_t, py_out = min(run([sys.executable, "-c", PY]) for _ in range(a.repeat))
    ours = json.loads(rust_out)
    theirs = json.loads(py_out)
    w_ours, w_theirs = ours["signals"]["motor"], theirs["w"]
    n = min(len(w_ours), len(w_theirs))
    diff = max(abs(w_ours[k] - w_theirs[k]) for k in range(n))
    stuck_ours = sum(1 for w in w_ours if w == 0.0)
    stuck_theirs = sum(1 for w in w_theirs if w == 0.0)
    print(f"motor with stick-slip friction, PI at 1 kHz with 8-bit PWM, 10 s ({n} samples)")
    print(f"  loopbook simulate (whole process): {rust_t * 1e3:8.1f} ms")
    print(f"  python + scipy solve_ivp:          {py_t * 1e3:8.1f} ms")
    print(f"  ratio: {py_t / rust_t:.0f}x (goal >= 100x)")
    print(f"  largest speed difference: {diff:.2e} rad/s; samples stuck at 0: {stuck_ours} and {stuck_theirs}")


if __name__ == "__main__":
    main()
