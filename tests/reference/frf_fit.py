#!/usr/bin/env python3
"""References for sim-core's first-order fit to frequency-response points (ident::frf).

Writes tests/reference/frf_fit.json, which tests/tests/frf_fit.rs checks
`fit_first_order_frf` against. Each case is a table of points of K e^(-jw theta)/(tau s + 1)
seen through a known factor F (the bench's velocity filter 1/(0.05 s + 1), or none), with
multiplicative noise in gain and additive noise in phase drawn from a fixed seed, as a student's
measured table would have. The reference is the minimum of the same cost sim-core minimises,
sum |(M(jw_i) - G_i)/|G_i||^2 with G_i = H_i/F(jw_i), found by scipy.optimize.least_squares
(trust-region reflective, tolerances at 1e-15) from several starts; the best start wins.

Run from the repository root (needs numpy and scipy, e.g. in bench/.venv):
    bench/.venv/bin/python tests/reference/frf_fit.py
"""

import json
from pathlib import Path

import numpy as np
import scipy
from scipy.optimize import least_squares

OUT = Path(__file__).with_name("frf_fit.json")


def model(p, w, fit_delay):
    k, tau = p[0], p[1]
    theta = p[2] if fit_delay else 0.0
    jw = 1j * w
    return k * np.exp(-jw * theta) / (tau * jw + 1.0)


def residuals(p, w, g, fit_delay):
    r = (model(p, w, fit_delay) - g) / np.abs(g)
    return np.concatenate([r.real, r.imag])


def fit(w, g, fit_delay):
    best = None
    for tau0 in (0.01, 0.05, 0.2, 1.0):
        p0 = [abs(g[0]), tau0] + ([0.001] if fit_delay else [])
        lo = [-np.inf, 1e-9] + ([0.0] if fit_delay else [])
        r = least_squares(
            residuals, p0, args=(w, g, fit_delay), bounds=(lo, np.inf),
            xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000,
        )
        if best is None or r.cost < best.cost:
            best = r
    return best


def case(name, k, tau, theta, w, noise_gain, noise_phase_deg, filt, fit_delay, seed):
    rng = np.random.default_rng(seed)
    w = np.asarray(w, dtype=float)
    h = model([k, tau, theta], w, True)
    f = 1.0 / (0.05 * 1j * w + 1.0) if filt else np.ones_like(w, dtype=complex)
    h = h * f
    gain = np.abs(h) * (1.0 + noise_gain * rng.standard_normal(w.size))
    phase = np.degrees(np.unwrap(np.angle(h))) + noise_phase_deg * rng.standard_normal(w.size)
    hm = gain * np.exp(1j * np.radians(phase))
    g = hm / f
    r = fit(w, g, fit_delay)
    cost = float(2.0 * r.cost)  # least_squares reports half the sum of squares
    return {
        "name": name,
        "w_rad_s": w.tolist(),
        "gain": gain.tolist(),
        "phase_deg": phase.tolist(),
        "filter": filt,
        "fit_delay": fit_delay,
        "k": float(r.x[0]),
        "tau_s": float(r.x[1]),
        "delay_s": float(r.x[2]) if fit_delay else 0.0,
        "cost": cost,
    }


def main():
    w_lab = [1.0, 3.0, 6.0, 10.0, 14.2, 20.0, 30.0]
    cases = [
        case("hexamotor table, 2 % gain and 1 deg phase noise", 2.42, 0.0705, 0.0, w_lab, 0.02, 1.0, True, False, 1),
        case("hexamotor table, 5 % and 3 deg", 2.42, 0.0705, 0.0, w_lab, 0.05, 3.0, True, False, 2),
        case("hexamotor table with a 7.5 ms delay, delay fitted", 2.42, 0.0705, 0.0075, w_lab, 0.02, 1.0, True, True, 3),
        case("slow plant without filter, wide band", 0.8, 1.7, 0.0, [0.05, 0.1, 0.3, 0.6, 1.0, 3.0, 10.0], 0.03, 2.0, False, False, 4),
        case("fast plant, few points", 12.0, 0.004, 0.0, [20.0, 100.0, 250.0, 600.0], 0.01, 0.5, False, False, 5),
    ]
    doc = {
        "source": f"scipy {scipy.__version__} least_squares (numpy {np.__version__}), tests/reference/frf_fit.py",
        "cases": cases,
    }
    OUT.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {OUT} ({len(cases)} cases)")


if __name__ == "__main__":
    main()
