#!/usr/bin/env python3
"""Reference generator for the shared PID vectors (tests/vectors/pid_*.csv).

`Pid.update` is a line-by-line transcription of the difference equations in docs/pid.md, in
Python floats (IEEE-754 double). Each case runs the controller in closed loop around a small
deterministic first-order plant, so that the error sequence exercises saturation, anti-windup and
the derivative filter the way a real run does. The CSV records the inputs (r, y) and the output u;
the replays feed r and y and compare u, so the plant itself is not part of the contract.

Live retuning (`retune_*.csv`): the gains change while the loop runs and the state (integral
contribution, filtered derivative, previous error) is kept, as `Pid::set_gains` in the firmware
and `Pid::retune` in sim-core promise. Those files carry the gains in effect at every row.

Run from the repository root:  python3 tests/vectors/gen_pid.py
"""

import math
import os

INF = math.inf


class Pid:
    """docs/pid.md, "One update, at sample k"."""

    def __init__(self, kp, ki, kd, tf, ts, u_min, u_max):
        self.kp, self.ki, self.kd, self.tf, self.ts = kp, ki, kd, tf, ts
        self.u_min, self.u_max = u_min, u_max
        self.reset()

    def reset(self):
        self.i = 0.0
        self.d = 0.0
        self.e_prev = None

    def update(self, r, y):
        e = r - y
        if self.e_prev is None:
            self.e_prev = e
        p = self.kp * e
        self.d = (self.tf * self.d + self.kd * (e - self.e_prev)) / (self.tf + self.ts)
        v = p + self.i + self.d
        u = min(max(v, self.u_min), self.u_max)
        if (v > self.u_max and self.ki * e > 0) or (v < self.u_min and self.ki * e < 0):
            i_next = self.i
        else:
            i_next = self.i + self.ki * self.ts * e
        self.i = min(max(i_next, self.u_min), self.u_max)
        self.e_prev = e
        return u


def plant(gain, tau, ts):
    """Exact ZOH discretisation of gain/(tau*s + 1): y[k+1] = a*y[k] + gain*(1-a)*u[k]."""
    a = math.exp(-ts / tau)
    return a, gain * (1.0 - a)


def run(params, reference, n, gain, tau, disturbance=lambda k: 0.0):
    pid = Pid(**params)
    a, b = plant(gain, tau, params["ts"])
    y = 0.0
    rows = []
    for k in range(n):
        r = reference(k)
        y_meas = y + disturbance(k)
        u = pid.update(r, y_meas)
        rows.append((r, y_meas, u))
        y = a * y + b * u
    return rows


def fmt(x):
    if x == INF:
        return "inf"
    if x == -INF:
        return "-inf"
    return repr(float(x))


def write(name, params, rows, folder):
    path = os.path.join(folder, "pid_%s.csv" % name)
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write(
            "# kp=%s ki=%s kd=%s tf=%s ts=%s u_min=%s u_max=%s\n"
            % tuple(fmt(params[k]) for k in ("kp", "ki", "kd", "tf", "ts", "u_min", "u_max"))
        )
        f.write("r,y,u\n")
        for r, y, u in rows:
            f.write("%s,%s,%s\n" % (fmt(r), fmt(y), fmt(u)))
    return path


def ripple(k):
    """A small deterministic measurement ripple, like encoder quantisation noise."""
    return 0.05 * math.sin(0.7 * k) + 0.02 * math.sin(2.3 * k + 0.4)


def square(k, period, level_hi, level_lo=0.0, delay=0):
    if k < delay:
        return level_lo
    return level_hi if ((k - delay) // (period // 2)) % 2 == 0 else level_lo


CASES = [
    # P only, as in the velocity lab: Kp = 1 on a 15 rad/s square reference, 12 V limits.
    ("p_only",
     dict(kp=1.0, ki=0.0, kd=0.0, tf=0.0, ts=0.005, u_min=-12.0, u_max=12.0),
     lambda k: square(k, 400, 15.0, 0.0, delay=20), 600, 2.42, 0.0705, ripple),
    # PI driven hard into both limits: conditional integration must stop the windup.
    ("pi_windup",
     dict(kp=0.8, ki=40.0, kd=0.0, tf=0.0, ts=0.005, u_min=-6.0, u_max=6.0),
     lambda k: (25.0, 5.0, -25.0, -3.0)[min(k // 200, 3)], 800, 2.42, 0.0705, ripple),
    # Full PID with a filtered derivative (position-like plant, slower pole).
    ("pid_filtered",
     dict(kp=2.0, ki=5.0, kd=0.08, tf=0.02, ts=0.005, u_min=-12.0, u_max=12.0),
     lambda k: 3.0 if k >= 10 else 0.0, 500, 1.5, 0.3, ripple),
    # Tf = 0: the derivative is a plain backward difference (kd/ts amplification of each step).
    ("pid_tf0",
     dict(kp=1.5, ki=2.0, kd=0.01, tf=0.0, ts=0.01, u_min=-12.0, u_max=12.0),
     lambda k: 2.0 * math.sin(0.05 * k), 400, 2.42, 0.0705, ripple),
    # No output limits at all: u_min = -inf, u_max = +inf, so the integral is never clamped.
    ("pi_unlimited",
     dict(kp=0.5, ki=10.0, kd=0.0, tf=0.0, ts=0.001, u_min=-INF, u_max=INF),
     lambda k: square(k, 1000, 8.0, -4.0), 1500, 2.42, 0.0705, ripple),
    # Negative references and asymmetric limits: saturation and anti-windup at u_min.
    ("pid_negative",
     dict(kp=3.0, ki=25.0, kd=0.05, tf=0.01, ts=0.005, u_min=-5.0, u_max=8.0),
     lambda k: -20.0 if k < 300 else -2.0, 600, 2.42, 0.0705, ripple),
]


# Live tuning of a PI velocity loop, as a student drags the Kp and Ki sliders during a run: a
# 15 rad/s step, then Ki raised (the output must not jump: the integral is a contribution to the
# output), then Kp raised while saturated, then both lowered, with a 12 V limit.
RETUNE = [
    ("pi",
     dict(kp=0.5, ki=5.0, kd=0.0, tf=0.0, ts=0.005, u_min=-12.0, u_max=12.0),
     {300: dict(ki=30.0), 500: dict(kp=2.5), 700: dict(kp=0.3, ki=2.0), 850: dict(kd=0.02, tf=0.01)},
     lambda k: 15.0 if k >= 20 else 0.0, 1000, 2.42, 0.0705, ripple),
]


def run_retune(params, schedule, reference, n, gain, tau, disturbance):
    pid = Pid(**params)
    a, b = plant(gain, tau, params["ts"])
    y = 0.0
    rows = []
    for k in range(n):
        for key, value in schedule.get(k, {}).items():
            setattr(pid, key, value)  # set_gains: new values, the state kept
        r = reference(k)
        y_meas = y + disturbance(k)
        u = pid.update(r, y_meas)
        rows.append((r, y_meas, u, pid.kp, pid.ki, pid.kd, pid.tf))
        y = a * y + b * u
    return rows


def write_retune(name, params, rows, folder):
    path = os.path.join(folder, "retune_%s.csv" % name)
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("# ts=%s u_min=%s u_max=%s\n" % tuple(fmt(params[k]) for k in ("ts", "u_min", "u_max")))
        f.write("r,y,u,kp,ki,kd,tf\n")
        for row in rows:
            f.write(",".join(fmt(x) for x in row) + "\n")
    return path


def main():
    folder = os.path.dirname(os.path.abspath(__file__))
    for name, params, reference, n, gain, tau, dist in CASES:
        rows = run(params, reference, n, gain, tau, dist)
        print(write(name, params, rows, folder))
    for name, params, schedule, reference, n, gain, tau, dist in RETUNE:
        rows = run_retune(params, schedule, reference, n, gain, tau, dist)
        print(write_retune(name, params, rows, folder))


if __name__ == "__main__":
    main()
