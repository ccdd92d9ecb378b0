#!/usr/bin/env python3
"""Reference values for sim-core, computed with python-control and scipy.

Writes tests/reference/golden.json, which tests/tests/reference.rs checks sim-core against.

Generated with (and refusing other versions unless --allow-other-versions is given):
    Python 3.11.7, python-control 0.10.2, scipy 1.17.1, numpy 2.4.6

Run from the repository root (bench/lsim_vs_scipy.sh creates bench/.venv; the generator also
needs python-control there):
    bench/.venv/bin/pip install control==0.10.2 scipy==1.17.1 numpy==2.4.6
    bench/.venv/bin/python tests/reference/generate.py
The output is deterministic up to the last digit: rerunning it with these versions reproduces
golden.json to rounding (a different BLAS or CPU can change the last bits of some values).

Sources, per quantity (each entry in the JSON also names its own source):
- step, impulse: control.step_response / control.impulse_response on an explicit grid
  t = k*dt (python-control simulates through the matrix exponential, so the samples are exact
  up to rounding).
- lsim: scipy.signal.lsim (interp=True is first-order hold, interp=False zero-order hold) for
  continuous models, scipy.signal.dlsim for discrete ones.
- bode: control.frequency_response; the phase is python-control's, unwrapped along the grid with
  numpy.unwrap (python-control wraps it to (-180, 180]; comparisons are modulo 360 degrees).
- poles, zeros: control.poles / control.zeros (numpy.roots of the coefficients). For models
  built with a repeated pole the exact (analytic) poles are recorded as well, because the roots
  of (s+1)^3 computed from its coefficients are only accurate to about eps^(1/3) ~ 6e-6.
- dcgain: control.dcgain; for a pole-zero cancellation at s = 0 python-control returns NaN
  (python-control issue #640), so the value of control.dcgain(control.minreal(G)) is recorded.
- margins: control.stability_margins (gain margin converted to dB, frequencies renamed to
  Loopbook's w_gain_crossover = |L| = 1 and w_phase_crossover = -180 degrees), cross-checked
  with scipy.optimize.brentq on the exact frequency response.
- bandwidth: control.bandwidth for continuous models (cross-checked with brentq); for discrete
  models python-control evaluates G at z = j*w instead of z = exp(j*w*Ts), so the reference
  there is brentq on |G(exp(j*w*Ts))| alone.
- stepinfo: control.step_info on a fine explicit grid (python-control reports sample times, not
  interpolated crossings, hence the 3-sample tolerance on times).
- c2d: control.c2d (scipy.signal.cont2discrete underneath), coefficients made monic.
- tf2ss: scipy.signal.tf2ss.
- connections: control.feedback / control.series / control.parallel, coefficients made monic.
"""

import argparse
import json
import math
import platform
import sys
import warnings
from pathlib import Path

import control as ct
import numpy as np
import scipy
import scipy.optimize as so
import scipy.signal as sig

EXPECTED = {"python-control": "0.10.2", "scipy": "1.17.1", "numpy": "2.4.6"}

# ---------------------------------------------------------------------------------------------
# Lab parameters (from the syllabus handouts)
# ---------------------------------------------------------------------------------------------
# HexaMotor velocity plant: K = 2.42 rad/s/V, tau = 0.0705 s; loop at 200 Hz (Ts = 5 ms).
HEXA_K, HEXA_TAU, HEXA_TS = 2.42, 0.0705, 0.005
# Seed example of the velocity-control handout: K = 10, tau = 0.05 s, P gain 10, sensor lag
# 1/(0.05 s + 1).
SEED_K, SEED_TAU, SEED_KP, LAG_TAU = 10.0, 0.05, 10.0, 0.05
# Ball and beam: double integrator b/s^2 with b = 5 g / 7, g = 9.8; PD placing zeta = 0.7,
# wn = 2 rad/s: kp = wn^2/b, kd = 2 zeta wn / b.
BB_B = 5.0 * 9.8 / 7.0
BB_ZETA, BB_WN = 0.7, 2.0
BB_KP, BB_KD = BB_WN**2 / BB_B, 2.0 * BB_ZETA * BB_WN / BB_B
# HexaMotor PI loop placing zeta = 0.7, wn = 30 rad/s: kp = (2 zeta wn tau - 1)/K,
# ki = wn^2 tau / K.
PI_ZETA, PI_WN = 0.7, 30.0
PI_KP = (2.0 * PI_ZETA * PI_WN * HEXA_TAU - 1.0) / HEXA_K
PI_KI = PI_WN**2 * HEXA_TAU / HEXA_K
# Gimbal motor (speed output): Kt = Ke = 3.1e-4, L = 8.6e-5 H, R = 2.6 ohm, J = 5.4e-5 kg m^2
# (platform load), viscous friction b = 5.3e-7 N m s. R/L ~ 3.0e4 1/s, mechanical pole
# ~ 1.05e-2 1/s.
GM_KT, GM_L, GM_R, GM_J, GM_B = 3.1e-4, 8.6e-5, 2.6, 5.4e-5, 5.3e-7


def tfc(num, den):
    return ct.tf(list(map(float, num)), list(map(float, den)))


def coeffs(g):
    """(num, den) of a SISO python-control TF, leading zeros trimmed, den monic."""
    num = np.atleast_1d(np.squeeze(np.asarray(g.num[0][0], dtype=float)))
    den = np.atleast_1d(np.squeeze(np.asarray(g.den[0][0], dtype=float)))
    num = np.trim_zeros(num, "f")
    den = np.trim_zeros(den, "f")
    if num.size == 0:
        num = np.array([0.0])
    lead = den[0]
    return (num / lead).tolist(), (den / lead).tolist()


def fnum(x):
    """A JSON number, or a string for the non-finite values JSON cannot hold."""
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def clist(z):
    z = np.asarray(z, dtype=complex)
    z = sorted(z.tolist(), key=lambda c: (c.real, c.imag))
    return [[float(c.real), float(c.imag)] for c in z]


# ---------------------------------------------------------------------------------------------
# Cases
# ---------------------------------------------------------------------------------------------
def build_cases():
    s = ct.tf("s")
    hexa = tfc([HEXA_K], [HEXA_TAU, 1.0])
    seed = tfc([SEED_K], [SEED_TAU, 1.0])
    lag = tfc([1.0], [LAG_TAU, 1.0])
    seed_l = SEED_KP * seed
    seed_l_lag = seed_l * lag
    pi_c = tfc([PI_KP, PI_KI], [1.0, 0.0])
    pi_l = pi_c * hexa
    bb_plant = tfc([BB_B], [1.0, 0.0, 0.0])
    bb_l = tfc([BB_KD, BB_KP], [1.0]) * bb_plant
    gimbal = tfc([GM_KT], [GM_L * GM_J, GM_L * GM_B + GM_R * GM_J, GM_R * GM_B + GM_KT**2])
    textbook_l = tfc([1.0], [1.0, 3.0, 2.0, 0.0])
    one = tfc([1.0], [1.0])
    del s

    cases = []

    def add(name, g, description, *, t_final, dt=None, n=401, wmin=None, wmax=None,
            margins=False, stepinfo=None, lsim=True, bode=True, exact_poles=None,
            exact_zeros=None, extra_steps=(), lsim_span=None):
        """t_final: step/impulse window; the grid is n points k*dt."""
        if dt is None:
            dt = t_final / (n - 1)
        cases.append(dict(name=name, g=g, description=description, t_final=t_final, dt=dt,
                          margins=margins, stepinfo=stepinfo, lsim=lsim, bode=bode,
                          wmin=wmin, wmax=wmax, exact_poles=exact_poles,
                          exact_zeros=exact_zeros, extra_steps=extra_steps,
                          lsim_span=lsim_span or t_final))

    add("first_order_unit", tfc([1], [1, 1]), "1/(s+1); analytic step 1 - exp(-t)",
        t_final=8.0, wmin=1e-2, wmax=1e2, margins=False,
        stepinfo=dict(t_final=10.0, n=20001))
    add("hexamotor", hexa, "HexaMotor velocity plant 2.42/(0.0705 s + 1)",
        t_final=0.5, wmin=0.1, wmax=1e4, margins=True,
        stepinfo=dict(t_final=0.6, n=24001))
    add("seed_example", seed, "handout seed example 10/(0.05 s + 1)",
        t_final=0.4, wmin=0.1, wmax=1e4, margins=True,
        stepinfo=dict(t_final=0.5, n=20001))
    add("seed_p_open_loop", seed_l, "P loop of the seed example, Kp = 10: L = 100/(0.05 s + 1)",
        t_final=0.4, wmin=0.1, wmax=1e5, margins=True)
    add("seed_p_closed_loop", ct.feedback(seed_l, one),
        "closed P loop of the seed example: feedback(10*G, 1)",
        t_final=0.01, wmin=1.0, wmax=1e6, stepinfo=dict(t_final=0.01, n=20001))
    add("seed_p_lag_open_loop", seed_l_lag, "P loop with sensor lag: 10*G/(0.05 s + 1)",
        t_final=0.5, wmin=0.1, wmax=1e5, margins=True)
    add("seed_p_lag_closed_loop", ct.feedback(seed_l, lag),
        "closed P loop with the sensor lag in the feedback path: feedback(10*G, 1/(0.05 s+1))",
        t_final=0.3, wmin=1.0, wmax=1e5, stepinfo=dict(t_final=0.5, n=20001))
    add("hexamotor_pi_open_loop", pi_l,
        "HexaMotor PI loop (zeta 0.7, wn 30 rad/s): L = (kp + ki/s)*2.42/(0.0705 s + 1)",
        t_final=0.5, wmin=0.1, wmax=1e4, margins=True)
    add("hexamotor_pi_closed_loop", ct.feedback(pi_l, one),
        "closed HexaMotor PI loop", t_final=0.4, wmin=0.1, wmax=1e4,
        stepinfo=dict(t_final=0.5, n=20001))
    add("ball_beam_plant", bb_plant, "ball and beam double integrator b/s^2, b = 5 g/7",
        t_final=3.0, wmin=1e-2, wmax=1e2, margins=False)
    add("ball_beam_pd_open_loop", bb_l, "ball and beam with PD (zeta 0.7, wn 2 rad/s)",
        t_final=5.0, wmin=1e-2, wmax=1e3, margins=True)
    add("ball_beam_pd_closed_loop", ct.feedback(bb_l, one),
        "closed ball-and-beam PD loop", t_final=8.0, wmin=1e-2, wmax=1e3,
        stepinfo=dict(t_final=10.0, n=20001))
    add("gimbal_motor_speed", gimbal,
        "stiff gimbal motor, speed per volt: Kt/((L s + R)(J s + b) + Kt Ke); poles ~ -3.0e4, -1.05e-2",
        t_final=500.0, n=1001, wmin=1e-4, wmax=1e7, margins=False,
        stepinfo=dict(t_final=1000.0, n=20001),
        extra_steps=[dict(t_final=4e-4, n=201)], lsim_span=200.0)
    add("triple_integrator", tfc([1], [1, 0, 0, 0]), "1/s^3; analytic step t^3/6",
        t_final=4.0, wmin=1e-2, wmax=1e2, margins=True,
        exact_poles=[0, 0, 0])
    add("triple_pole", tfc([1], [1, 3, 3, 1]), "1/(s+1)^3", t_final=15.0, wmin=1e-2, wmax=1e2,
        margins=True, stepinfo=dict(t_final=20.0, n=20001), exact_poles=[-1, -1, -1])
    add("double_pole", tfc([1], [1, 2, 1]), "1/(s+1)^2; analytic step 1 - (1+t) exp(-t)",
        t_final=10.0, wmin=1e-2, wmax=1e2, stepinfo=dict(t_final=15.0, n=20001),
        exact_poles=[-1, -1])
    add("lightly_damped", tfc([100], [1, 1, 100]), "100/(s^2 + s + 100): wn = 10, zeta = 0.05",
        t_final=10.0, n=1001, wmin=0.1, wmax=1e3, margins=True,
        stepinfo=dict(t_final=12.0, n=24001))
    add("nonminimum_phase", tfc([-1, 2], [1, 4, 3]), "(-s+2)/((s+1)(s+3)): zero at s = +2",
        t_final=8.0, wmin=1e-2, wmax=1e3, margins=True, stepinfo=dict(t_final=10.0, n=20001))
    add("cancellation_at_origin", tfc([1, 0], [1, 1, 0]), "s/(s(s+1)): cancels to 1/(s+1)",
        t_final=8.0, wmin=1e-2, wmax=1e2, margins=False)
    add("feedthrough_offset", tfc([1, 2], [1, 1]), "(s+2)/(s+1): y(0+) = 1, y(inf) = 2",
        t_final=8.0, wmin=1e-2, wmax=1e2, stepinfo=dict(t_final=10.0, n=20001))
    add("matlab_stepinfo_example", tfc([1, 5, 5], [1, 1.65, 5, 6.5, 2]),
        "MATLAB stepinfo help example (s^2+5s+5)/(s^4+1.65s^3+5s^2+6.5s+2)",
        t_final=40.0, n=801, wmin=1e-2, wmax=1e2, margins=True,
        stepinfo=dict(t_final=60.0, n=30001))
    add("textbook_loop", textbook_l, "1/(s(s+1)(s+2)): GM = 6 (15.56 dB) at sqrt(2) rad/s",
        t_final=10.0, wmin=1e-2, wmax=1e2, margins=True)
    add("unstable_first_order", tfc([1], [1, -1]), "1/(s-1), unstable", t_final=3.0,
        wmin=1e-2, wmax=1e2, margins=False)
    add("marginal_oscillator", tfc([1], [1, 0, 1]), "1/(s^2+1), undamped", t_final=20.0,
        bode=False, margins=False)

    # Discrete models (c2d): responses on their own sample grid.
    def addd(name, g, description, *, n=201, margins=False, stepinfo=None):
        ts = float(g.dt)
        cases.append(dict(name=name, g=g, description=description, t_final=(n - 1) * ts, dt=ts,
                          margins=margins, stepinfo=stepinfo, lsim=True, bode=True,
                          wmin=None, wmax=None, exact_poles=None, exact_zeros=None,
                          extra_steps=(), lsim_span=(n - 1) * ts))

    addd("hexamotor_zoh_5ms", ct.c2d(hexa, HEXA_TS, "zoh"), "c2d(HexaMotor, 5 ms, zoh)",
         stepinfo=dict(n=401))
    addd("hexamotor_tustin_5ms", ct.c2d(hexa, HEXA_TS, "tustin"),
         "c2d(HexaMotor, 5 ms, tustin)", stepinfo=dict(n=401))
    addd("double_pole_zoh_100ms", ct.c2d(tfc([1], [1, 2, 1]), 0.1, "zoh"),
         "c2d(1/(s+1)^2, 0.1 s, zoh)", stepinfo=dict(n=201))
    addd("double_pole_tustin_100ms", ct.c2d(tfc([1], [1, 2, 1]), 0.1, "tustin"),
         "c2d(1/(s+1)^2, 0.1 s, tustin)")
    addd("textbook_loop_zoh_50ms", ct.c2d(textbook_l, 0.05, "zoh"),
         "c2d(1/(s(s+1)(s+2)), 0.05 s, zoh) as a loop", margins=True)
    addd("hexamotor_pi_loop_zoh_5ms", ct.c2d(pi_l, HEXA_TS, "zoh"),
         "c2d(HexaMotor PI loop, 5 ms, zoh) as a loop", margins=True)
    return cases, dict(hexa=hexa, seed=seed, lag=lag, seed_l=seed_l, pi_c=pi_c, bb_plant=bb_plant,
                       bb_l=bb_l, gimbal=gimbal, one=one)


# ---------------------------------------------------------------------------------------------
# Computations
# ---------------------------------------------------------------------------------------------
def grid(t_final, dt):
    n = int(round(t_final / dt)) + 1
    return np.arange(n) * dt


def lsim_inputs(n, dt):
    """Sine, ramp and square waves on t = k*dt, k < n."""
    k = np.arange(n)
    t = k * dt
    span = (n - 1) * dt
    sine = np.sin(2.0 * np.pi * 3.0 * t / span)
    ramp = t / span
    half = max(1, (n - 1) // 8)
    square = np.where((k // half) % 2 == 0, 1.0, -1.0)
    return {"sine": sine, "ramp": ramp, "square": square}


def freq_eval(g, w):
    if g.isdtime(strict=True):
        x = np.exp(1j * w * float(g.dt))
    else:
        x = 1j * w
    num, den = coeffs(g)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.polyval(num, x) / np.polyval(den, x)


def refine_margins(g, pc):
    """Independent check of python-control's margins with brentq on the exact response."""
    gm, pm, _, wpc, wgc, _ = pc
    out = {}
    if np.isfinite(wpc):
        f = lambda w: freq_eval(g, w).imag
        lo, hi = wpc * (1 - 1e-3), wpc * (1 + 1e-3)
        if f(lo) * f(hi) < 0:
            w = so.brentq(f, lo, hi, xtol=1e-15, rtol=1e-15)
            out["w_phase_crossover"] = w
            out["gain_margin"] = 1.0 / abs(freq_eval(g, w))
    if np.isfinite(wgc):
        f = lambda w: abs(freq_eval(g, w)) - 1.0
        lo, hi = wgc * (1 - 1e-3), wgc * (1 + 1e-3)
        if f(lo) * f(hi) < 0:
            w = so.brentq(f, lo, hi, xtol=1e-15, rtol=1e-15)
            out["w_gain_crossover"] = w
            out["phase_margin_deg"] = np.remainder(np.angle(freq_eval(g, w), deg=True), 360) - 180
    return out


def end_crossings(g, dc):
    """Phase crossovers at the ends of the frequency axis, which control.stability_margins leaves
    out: w = 0 when the DC gain is finite and negative, and w = pi/Ts (z = -1) for a discrete
    loop whose response there is real and negative. Each is checked on the closed loop: the
    poles of 1 + k L cross the stability boundary between k = 0.99 GM and k = 1.01 GM."""
    num, den = coeffs(g)
    ts = float(g.dt) if g.isdtime(strict=True) else None
    found = []
    if np.isfinite(dc) and dc < 0:
        found.append((1.0 / abs(dc), 0.0))
    if ts:
        h = np.polyval(num, -1.0) / np.polyval(den, -1.0)
        if np.isfinite(h) and h < 0:
            found.append((1.0 / abs(h), math.pi / ts))
    for gm, _ in found:
        def worst(k):
            r = np.roots(np.polyadd(den, k * np.asarray(num)))
            return max(abs(r)) - 1.0 if ts else max(r.real)
        assert worst(0.99 * gm) < 0 < worst(1.01 * gm), (gm, worst(0.99 * gm), worst(1.01 * gm))
    return found


def bandwidth_brentq(g, dc, w_hint=None):
    target = abs(dc) * 10 ** (-3 / 20)
    ts = float(g.dt) if g.isdtime(strict=True) else None
    w_top = (math.pi / ts) * (1 - 1e-12) if ts else 1e12
    w = np.logspace(-8, math.log10(w_top), 200001)
    m = np.abs(freq_eval(g, w))
    idx = np.nonzero(m < target)[0]
    if idx.size == 0:
        return None
    i = idx[0]
    return so.brentq(lambda x: abs(freq_eval(g, x)) - target, w[i - 1], w[i],
                     xtol=1e-16, rtol=4 * np.finfo(float).eps)


def compute_case(c):
    g = c["g"]
    num, den = coeffs(g)
    discrete = g.isdtime(strict=True)
    ts = float(g.dt) if discrete else None
    out = {"name": c["name"], "description": c["description"], "num": num, "den": den, "ts": ts}

    # Step and impulse on explicit grids.
    steps = []
    for spec in [dict(t_final=c["t_final"], dt=c["dt"])] + [
            dict(t_final=e["t_final"], dt=e["t_final"] / (e["n"] - 1)) for e in c["extra_steps"]]:
        t = grid(spec["t_final"], spec["dt"])
        y = ct.step_response(g, T=t).outputs
        steps.append({"t_final": spec["t_final"], "dt": spec["dt"], "n": len(t),
                      "y": np.asarray(y, dtype=float).tolist()})
    out["step"] = {"source": "control.step_response", "grids": steps}
    t = grid(c["t_final"], c["dt"])
    y = ct.impulse_response(g, T=t).outputs
    out["impulse"] = {"source": "control.impulse_response", "t_final": c["t_final"],
                      "dt": c["dt"], "n": len(t), "y": np.asarray(y, dtype=float).tolist()}

    # lsim.
    if c["lsim"]:
        n = 201
        dt = c["lsim_span"] / (n - 1)
        if discrete:
            dt = ts
        t = np.arange(n) * dt
        inputs = lsim_inputs(n, dt)
        runs = []
        for kind, u in inputs.items():
            if discrete:
                _, y = sig.dlsim((np.array(num), np.array(den), ts), u, t)[:2]
                runs.append({"input": kind, "hold": "zoh", "source": "scipy.signal.dlsim",
                             "y": np.asarray(y, dtype=float).ravel().tolist()})
            else:
                for hold, interp in (("foh", True), ("zoh", False)):
                    _, y, _ = sig.lsim((num, den), u, t, interp=interp)
                    runs.append({"input": kind, "hold": hold,
                                 "source": f"scipy.signal.lsim(interp={interp})",
                                 "y": np.asarray(y, dtype=float).ravel().tolist()})
        out["lsim"] = {"dt": dt, "n": n, "inputs": {k: v.tolist() for k, v in inputs.items()},
                       "runs": runs}

    # Bode.
    if c["bode"]:
        if discrete:
            w = np.logspace(-2, math.log10(0.95 * math.pi / ts), 161)
        else:
            decades = math.log10(c["wmax"] / c["wmin"])
            w = np.logspace(math.log10(c["wmin"]), math.log10(c["wmax"]),
                            int(round(20 * decades)) + 1)
        r = ct.frequency_response(g, w)
        mag = np.asarray(r.magnitude, dtype=float).ravel()
        phase = np.degrees(np.unwrap(np.asarray(r.phase, dtype=float).ravel()))
        # Cross-check python-control against a direct Horner evaluation.
        h = freq_eval(g, w)
        assert np.allclose(np.abs(h), mag, rtol=1e-12, atol=0), c["name"]
        out["bode"] = {"source": "control.frequency_response (phase unwrapped with numpy.unwrap)",
                       "w": w.tolist(), "mag": mag.tolist(), "phase_deg": phase.tolist()}

    # Poles and zeros.
    out["poles"] = {"source": "control.poles", "values": clist(ct.poles(g))}
    if c["exact_poles"] is not None:
        out["poles"]["exact"] = clist(c["exact_poles"])
        out["poles"]["exact_source"] = "analytic (the model is built from these poles)"
    out["zeros"] = {"source": "control.zeros", "values": clist(ct.zeros(g))}

    # DC gain.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        dc = ct.dcgain(g)
    dc_source = "control.dcgain"
    if np.isnan(dc):
        dc = ct.dcgain(ct.minreal(g, verbose=False))
        dc_source = "control.dcgain(control.minreal(G)); control.dcgain(G) itself is NaN (python-control #640)"
    x0 = 1.0 if discrete else 0.0
    at_boundary = [p for p in np.atleast_1d(ct.poles(g)) if abs(p - x0) <= 1e-9]
    if np.isfinite(dc) and at_boundary and abs(np.polyval(num, x0)) > 1e-9 * max(map(abs, num)):
        # A pole at the boundary point whose coefficients carry a rounding residue (c2d output):
        # python-control divides by that residue. The model is an integrator: the DC gain is
        # infinite with the sign of the large finite value.
        dc_source = (f"{dc_source} gives {dc:.6g} (division by the rounding residue of a pole at "
                     f"{'z = 1' if discrete else 's = 0'}); the model integrates, so the limit is infinite")
        dc = math.copysign(math.inf, dc)
    out["dcgain"] = {"source": dc_source, "value": fnum(dc)}

    # Margins.
    if c["margins"]:
        with warnings.catch_warnings(record=True) as wlist:
            warnings.simplefilter("always")
            pc = ct.stability_margins(g)
        method_note = "; ".join(str(x.message) for x in wlist)
        if pc[3] == 0.0:
            # The 'poly' method turns the rounding residue of a pole at z = 1 (a c2d integrator)
            # into a phase crossing at w = 0; the 'frd' method does not.
            pc = ct.stability_margins(g, method="frd")
            method_note = ("method='frd': the default 'poly' method reports a spurious phase "
                           "crossing at w = 0 with GM = 4.6e-14 from the rounding residue of the "
                           "integrator pole at z = 1")
        gm, pm, _, wpc, wgc, _ = pc
        ref = refine_margins(g, pc)
        # Self-check: python-control and brentq agree.
        for key, val in (("w_phase_crossover", wpc), ("gain_margin", gm),
                         ("w_gain_crossover", wgc), ("phase_margin_deg", pm)):
            if key in ref:
                assert abs(ref[key] - val) <= 1e-6 * max(1.0, abs(val)), (c["name"], key, ref[key], val)
        none = lambda x: None if not np.isfinite(x) else float(x)
        source = "control.stability_margins" + (f" ({method_note})" if method_note else "")
        # The crossing closest to 0 dB, as control.stability_margins chooses, among its own and
        # those at the ends of the axis that it does not consider.
        for gm_end, w_end in end_crossings(g, dc):
            if not np.isfinite(gm) or abs(math.log(gm_end)) < abs(math.log(gm)):
                gm, wpc = gm_end, w_end
                source += (f"; the gain margin is at w = {'0' if w_end == 0 else 'pi/Ts'}, which "
                           "control.stability_margins does not consider: L is real and negative "
                           "there, and the closed-loop poles of 1 + k L cross the stability "
                           "boundary between k = 0.99 GM and 1.01 GM")
        out["margin"] = {
            "source": source,
            "check": "scipy.optimize.brentq on the exact frequency response agrees to 1e-6",
            "gain_margin_db": None if not np.isfinite(gm) else float(20 * np.log10(gm)),
            "phase_margin_deg": none(pm),
            "w_gain_crossover": none(wgc),
            "w_phase_crossover": none(wpc),
        }

    # Bandwidth (only where the DC gain is finite and non-zero).
    if np.isfinite(dc) and dc != 0:
        bw_b = bandwidth_brentq(g, dc)
        if discrete:
            bw, src = bw_b, "scipy.optimize.brentq on |G(exp(j w Ts))| (control.bandwidth evaluates discrete models at z = j w)"
        else:
            g_bw = ct.minreal(g, verbose=False) if dc_source != "control.dcgain" else g
            bw = ct.bandwidth(g_bw)
            src = "control.bandwidth"
            if bw_b is None:
                assert np.isinf(bw), (c["name"], bw)
            elif np.isinf(bw):
                # python-control searches only its default frequency grid, which can end
                # before the drop (e.g. past a resonance peak).
                src = ("scipy.optimize.brentq on |G(j w)| on a grid to 1e12 rad/s; control.bandwidth "
                       "returns inf because its default frequency grid ends before the gain drops")
                bw = bw_b
            else:
                assert abs(bw - bw_b) <= 1e-9 * bw_b, (c["name"], bw, bw_b)
                src += " (brentq on the exact response agrees to 1e-9)"
        out["bandwidth"] = {"source": src, "value": None if bw is None or not np.isfinite(bw) else float(bw)}

    # stepinfo.
    if c["stepinfo"] is not None:
        si = c["stepinfo"]
        if discrete:
            n = si["n"]
            dt = ts
            t_final = (n - 1) * ts
        else:
            n = si["n"]
            t_final = si["t_final"]
            dt = t_final / (n - 1)
        t = grid(t_final, dt)
        variants = [("default", {}), ("settling_5pct_rise_5_95",
                                      dict(SettlingTimeThreshold=0.05, RiseTimeLimits=(0.05, 0.95)))]
        infos = []
        for label, kw in variants:
            info = ct.step_info(g, T=t, **kw)
            infos.append({
                "variant": label,
                "settling_threshold": kw.get("SettlingTimeThreshold", 0.02),
                "rise_limits": list(kw.get("RiseTimeLimits", (0.1, 0.9))),
                "rise_time": fnum(info["RiseTime"]),
                "settling_time": fnum(info["SettlingTime"]),
                "settling_min": fnum(info["SettlingMin"]),
                "settling_max": fnum(info["SettlingMax"]),
                "overshoot": fnum(info["Overshoot"]),
                "undershoot": fnum(info["Undershoot"]),
                "peak": fnum(info["Peak"]),
                "peak_time": fnum(info["PeakTime"]),
                "steady_state": fnum(info["SteadyStateValue"]),
            })
        out["stepinfo"] = {"source": "control.step_info(G, T) (times are sample times)",
                           "t_final": t_final, "dt": dt, "n": len(t), "results": infos}

    # tf -> ss.
    if not discrete and len(num) <= len(den):
        a, b, cc, d = sig.tf2ss(num, den)
        out["tf2ss"] = {"source": "scipy.signal.tf2ss", "a": np.asarray(a).tolist(),
                        "b": np.asarray(b).ravel().tolist(), "c": np.asarray(cc).ravel().tolist(),
                        "d": float(np.asarray(d).ravel()[0])}
    return out


def c2d_table(m):
    rows = []
    items = [
        ("hexamotor", m["hexa"], HEXA_TS),
        ("seed_example", m["seed"], 0.005),
        ("double_pole", tfc([1], [1, 2, 1]), 0.1),
        ("lightly_damped", tfc([100], [1, 1, 100]), 0.01),
        ("nonminimum_phase", tfc([-1, 2], [1, 4, 3]), 0.1),
        ("feedthrough_offset", tfc([1, 2], [1, 1]), 0.1),
        ("ball_beam_pd_closed_loop", ct.feedback(m["bb_l"], m["one"]), 0.01),
        ("gimbal_motor_speed", m["gimbal"], 1e-4),
        ("triple_pole", tfc([1], [1, 3, 3, 1]), 0.2),
    ]
    for name, g, ts in items:
        num, den = coeffs(g)
        for method in ("zoh", "tustin"):
            nd, dd = coeffs(ct.c2d(g, ts, method))
            rows.append({"name": name, "num": num, "den": den, "ts": ts, "method": method,
                         "source": f"control.c2d(G, {ts}, '{method}')", "num_d": nd, "den_d": dd})
    return rows


def connections_table(m):
    rows = []

    def row(name, op, g, h, sign, result):
        gn, gd = coeffs(g)
        hn, hd = coeffs(h)
        rn, rd = coeffs(result)
        rows.append({"name": name, "op": op, "g": {"num": gn, "den": gd},
                     "h": {"num": hn, "den": hd}, "sign": sign,
                     "source": f"control.{op}", "num": rn, "den": rd})

    row("seed_p_loop", "feedback", m["seed_l"], m["one"], -1, ct.feedback(m["seed_l"], m["one"]))
    row("seed_p_lag_loop", "feedback", m["seed_l"], m["lag"], -1,
        ct.feedback(m["seed_l"], m["lag"]))
    row("seed_positive_feedback", "feedback", m["seed"], m["lag"], 1,
        ct.feedback(m["seed"], m["lag"], sign=1))
    row("hexamotor_pi_series", "series", m["pi_c"], m["hexa"], None,
        ct.series(m["pi_c"], m["hexa"]))
    row("ball_beam_pd_loop", "feedback", m["bb_l"], m["one"], -1, ct.feedback(m["bb_l"], m["one"]))
    row("lag_parallel", "parallel", m["seed"], m["lag"], None, ct.parallel(m["seed"], m["lag"]))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).with_name("golden.json")))
    ap.add_argument("--allow-other-versions", action="store_true")
    args = ap.parse_args()

    versions = {"python": platform.python_version(), "python-control": ct.__version__,
                "scipy": scipy.__version__, "numpy": np.__version__}
    for k, v in EXPECTED.items():
        if versions[k] != v and not args.allow_other_versions:
            sys.exit(f"error: {k} {versions[k]} found, the golden values are pinned to {v} "
                     "(pass --allow-other-versions to regenerate anyway)")

    cases, models = build_cases()
    doc = {
        "generator": {
            "script": "tests/reference/generate.py",
            "command": "bench/.venv/bin/python tests/reference/generate.py",
            "versions": versions,
        },
        "conventions": {
            "polynomials": "descending powers, denominator monic",
            "time_grid": "t = k*dt, k = 0..n-1",
            "lsim_inputs": "sine: sin(2 pi 3 t / span); ramp: t / span; square: +1/-1 switching every (n-1)//8 samples",
            "bode_phase": "degrees; compare modulo 360; unwrapped along the grid",
            "margins": "gain margin in dB; w_gain_crossover where |L| = 1, w_phase_crossover where the phase is -180 degrees; null = infinite or none",
            "non_finite": "the strings 'inf', '-inf', 'nan' stand for values JSON cannot hold",
            "parameters": {
                "hexamotor": {"K": HEXA_K, "tau": HEXA_TAU, "Ts": HEXA_TS},
                "seed": {"K": SEED_K, "tau": SEED_TAU, "Kp": SEED_KP, "sensor_tau": LAG_TAU},
                "hexamotor_pi": {"zeta": PI_ZETA, "wn": PI_WN, "kp": PI_KP, "ki": PI_KI},
                "ball_beam": {"b": BB_B, "zeta": BB_ZETA, "wn": BB_WN, "kp": BB_KP, "kd": BB_KD},
                "gimbal": {"Kt": GM_KT, "Ke": GM_KT, "L": GM_L, "R": GM_R, "J": GM_J, "b": GM_B},
            },
        },
        "cases": [compute_case(c) for c in cases],
        "c2d": c2d_table(models),
        "connections": connections_table(models),
    }
    text = json.dumps(doc, allow_nan=False, separators=(",", ":"))
    Path(args.out).write_text(text + "\n")
    print(f"wrote {args.out}: {len(doc['cases'])} cases, {len(doc['c2d'])} c2d rows, "
          f"{len(doc['connections'])} connections, {len(text) / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
