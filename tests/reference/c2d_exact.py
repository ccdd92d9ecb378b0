#!/usr/bin/env python3
"""Exact references for c2d (zero-order hold and Tustin), in 50-digit arithmetic with mpmath.

Writes tests/reference/c2d_exact.json, which tests/tests/c2d_exact.rs checks sim-core against
to 1e-12 relative in every coefficient. Rounding the results to double is the only error in
the reference: every intermediate step carries 50 significant digits, so the cancellations that
cost double-precision methods their digits (scipy's cont2discrete is off by 7e-10 on the first
case) cost nothing here.

Two independent methods are used for zero-order hold and must agree to 1e-35:
- residues: G(z) = (1 - 1/z) Z{G(s)/s} = r0 + sum_i r_i (z - 1)/(z - exp(p_i T)) for distinct
  non-zero poles, with r0 = G(0) and r_i = N(p_i) / (p_i D'(p_i));
- the matrix exponential: expm([[A T, B T], [0, 0]]) of the controllable canonical realisation,
  the characteristic polynomial of Ad (Faddeev-LeVerrier) and the Markov parameters
  C Ad^(k-1) Bd convolved with it. This one also covers integrators and repeated poles.
Tustin substitutes s = (2/T)(z - 1)/(z + 1) into the polynomials.

Run from the repository root (needs mpmath, e.g. in bench/.venv):
    bench/.venv/bin/pip install mpmath==1.4.1
    bench/.venv/bin/python tests/reference/c2d_exact.py
The cases are drawn from a fixed seed, so the output is reproducible.
"""

import json
import random
from pathlib import Path

import mpmath as mp

mp.mp.dps = 50
SEED = 20261217


def pmul(p, q):
    out = [mp.mpc(0)] * (len(p) + len(q) - 1)
    for i, x in enumerate(p):
        for j, y in enumerate(q):
            out[i + j] += x * y
    return out


def from_roots(roots):
    p = [mp.mpc(1)]
    for r in roots:
        p = pmul(p, [mp.mpc(1), -r])
    return p


def monic(num, den):
    lead = den[0]
    return [x / lead for x in num], [x / lead for x in den]


def pad(num, n):
    return [mp.mpf(0)] * (n + 1 - len(num)) + list(num)


def zoh_residues(num, den, poles, T):
    n = len(den) - 1
    num = pad(num, n)
    N = lambda s: mp.polyval(num, s)
    dD = lambda s: mp.polyval([c * (n - i) for i, c in enumerate(den[:-1])], s)
    r0 = N(0) / mp.polyval(den, 0)
    a = [mp.exp(p * T) for p in poles]
    r = [N(p) / (p * dD(p)) for p in poles]
    dd = from_roots(a)
    nn = [r0 * c for c in dd]
    for i in range(n):
        q = from_roots([a[j] for j in range(n) if j != i] + [mp.mpf(1)])
        for k in range(len(q)):
            nn[k] += r[i] * q[k]
    return [mp.re(x) for x in nn], [mp.re(x) for x in dd]


def zoh_expm(num, den, T):
    n = len(den) - 1
    num = pad(num, n)
    d = num[0]
    m = mp.zeros(n + 1, n + 1)
    for j in range(n):
        m[0, j] = -den[j + 1] * T
    for i in range(1, n):
        m[i, i - 1] = T
    m[0, n] = T
    e = mp.expm(m)
    ad = e[0:n, 0:n]
    bd = e[0:n, n]
    c = [num[k + 1] - d * den[k + 1] for k in range(n)]
    # Characteristic polynomial of Ad by Faddeev-LeVerrier.
    coeffs = [mp.mpf(1)]
    mk = mp.eye(n)
    for k in range(1, n + 1):
        am = ad * mk
        ck = -sum(am[i, i] for i in range(n)) / k
        coeffs.append(ck)
        mk = am + ck * mp.eye(n)
    h = [d]
    v = bd
    for _ in range(n):
        h.append(sum(c[i] * v[i] for i in range(n)))
        v = ad * v
    nd = [sum(coeffs[j] * h[m_ - j] for j in range(m_ + 1)) for m_ in range(n + 1)]
    return nd, coeffs


def tustin(num, den, T):
    n = len(den) - 1
    num = pad(num, n)
    c = 2 / T

    def mapped(p):
        acc = [mp.mpf(0)] * (n + 1)
        for k, b in enumerate(p):
            term = [mp.mpf(1)]
            for _ in range(n - k):
                term = pmul(term, [mp.mpf(1), mp.mpf(-1)])
            for _ in range(k):
                term = pmul(term, [mp.mpf(1), mp.mpf(1)])
            w = b * c ** (n - k)
            off = n + 1 - len(term)
            for i, t in enumerate(term):
                acc[off + i] += w * mp.re(t)
        return acc

    return mapped(num), mapped(den)


def tustin_monic(num, den, T):
    tn, td = tustin(num, den, T)
    return [x / td[0] for x in tn], [x / td[0] for x in td]


def conditions(method, num, den, exact):
    """Condition number of each output coefficient with respect to relative perturbations of
    the input coefficients (the rounding any double-precision model carries):
    kappa_k = sum_j |d b_k / d c_j| |c_j| / |b_k|, by finite differences in 50 digits. An
    output coefficient that is a small difference of large terms has a large kappa: no
    algorithm working from the double coefficients can know it to better than eps * kappa."""
    delta = mp.mpf(10) ** -20
    out_num = [mp.mpf(0)] * len(exact[0])
    out_den = [mp.mpf(0)] * len(exact[1])
    inputs = [("num", i) for i in range(len(num))] + [("den", i) for i in range(1, len(den))]
    for which, i in inputs:
        a, b = list(num), list(den)
        target = a if which == "num" else b
        if target[i] == 0:
            continue
        target[i] = target[i] * (1 + delta)
        pn, pd = method(a, b)
        for k in range(len(out_num)):
            out_num[k] += abs(pn[k] - exact[0][k]) / delta
        for k in range(len(out_den)):
            out_den[k] += abs(pd[k] - exact[1][k]) / delta
    rel = lambda acc, ex: [float(x / abs(e)) if e != 0 else (0.0 if x == 0 else float("inf")) for x, e in zip(acc, ex)]
    return rel(out_num, exact[0]), rel(out_den, exact[1])


def case_list(rng):
    cases = [
        # The case where scipy's cont2discrete is off by 7e-10 and the former sim-core by 3e-9.
        ("40/((s+1)(s+2)(s+5)), T = 5 ms", [40.0], [[-1.0, 0.0], [-2.0, 0.0], [-5.0, 0.0]], 0.005),
        ("HexaMotor 2.42/(0.0705 s + 1), T = 5 ms", [2.42 / 0.0705], [[-1 / 0.0705, 0.0]], 0.005),
        ("stiff motor 300/((s+3e4)(s+1e-2)), T = 5 ms", [300.0], [[-3e4, 0.0], [-1e-2, 0.0]], 0.005),
        ("slow 1/(1000 s + 1)^2 as distinct neighbours, T = 5 ms", [1e-6], [[-1e-3, 0.0], [-1.001e-3, 0.0]], 0.005),
        ("lightly damped 16/(s^2+2s+16), T = 10 ms", [16.0], [[-1.0, 15 ** 0.5], [-1.0, -(15 ** 0.5)]], 0.01),
        ("integrator 1/(s(s+1)(s+2)), T = 50 ms", [1.0], [[0.0, 0.0], [-1.0, 0.0], [-2.0, 0.0]], 0.05),
        ("double integrator 7/s^2, T = 20 ms", [7.0], [[0.0, 0.0], [0.0, 0.0]], 0.02),
        ("repeated 1/(s+1)^3, T = 0.1 s", [1.0], [[-1.0, 0.0]] * 3, 0.1),
    ]
    out = []
    for name, k, poles, T in cases:
        out.append({"name": name, "zeros": [], "gain": k[0], "poles": poles, "ts": T})
    # Random stable systems: 1 to 6 poles (real or complex pairs, spread over three decades),
    # zeros up to the pole count (biproper included), sample times from 1e-4 to 1 of the
    # slowest time constant.
    for i in range(40):
        n = rng.randint(1, 6)
        poles = []
        while len(poles) < n:
            mag = 10 ** rng.uniform(-1.5, 1.5)
            if len(poles) + 2 <= n and rng.random() < 0.4:
                zeta = rng.uniform(0.05, 0.95)
                re, im = -zeta * mag, mag * (1 - zeta * zeta) ** 0.5
                poles += [[re, im], [re, -im]]
            else:
                poles.append([-mag, 0.0])
        nz = rng.randint(0, n)
        zeros = []
        while len(zeros) < nz:
            if len(zeros) + 2 <= nz and rng.random() < 0.3:
                re, im = rng.uniform(-5, 5), rng.uniform(0.1, 5)
                zeros += [[re, im], [re, -im]]
            else:
                zeros.append([rng.uniform(-10, 10), 0.0])
        slow = min(abs(complex(*p)) for p in poles)
        T = (1 / slow) * 10 ** rng.uniform(-4, 0)
        out.append({"name": f"random {i}", "zeros": zeros, "gain": 10 ** rng.uniform(-1, 2), "poles": poles, "ts": T})
    return out


def real_poly(roots, k):
    p = from_roots([mp.mpc(*r) for r in roots])
    return [mp.re(x) * k for x in p]


def main():
    rng = random.Random(SEED)
    rows = []
    for c in case_list(rng):
        # Coefficients as the test will build them in double: num and den from the roots,
        # rounded to double, then taken as exact.
        num = [float(x) for x in real_poly(c["zeros"], mp.mpf(c["gain"]))]
        den = [float(x) for x in real_poly(c["poles"], mp.mpf(1))]
        numx = [mp.mpf(x) for x in num]
        denx = [mp.mpf(x) for x in den]
        T = mp.mpf(c["ts"])
        nd, dd = zoh_expm(numx, denx, T)
        distinct = len({tuple(p) for p in c["poles"]}) == len(c["poles"])
        if distinct and all(p != [0.0, 0.0] for p in c["poles"]):
            exact_poles = mp.polyroots(denx, maxsteps=500, extraprec=500)
            nr, dr = zoh_residues(numx, denx, exact_poles, T)
            scale = max(abs(x) for x in nd)
            for a, b in zip(pad(nr, len(nd) - 1), nd):
                assert abs(a - b) <= mp.mpf(10) ** -35 * scale, (c["name"], a, b)
            for a, b in zip(dr, dd):
                assert abs(a - b) <= mp.mpf(10) ** -35, (c["name"], a, b)
            method = "residues and matrix exponential agree to 1e-35"
        else:
            method = "matrix exponential (integrator or repeated pole)"
        tn, td = tustin(numx, denx, T)
        lead = td[0]
        tn, td = [x / lead for x in tn], [x / lead for x in td]
        zcond = conditions(lambda a, b: zoh_expm(a, b, T), numx, denx, (nd, dd))
        tcond = conditions(lambda a, b: tustin_monic(a, b, T), numx, denx, (tn, td))
        rows.append({
            "name": c["name"],
            "num": num,
            "den": den,
            "ts": c["ts"],
            "zoh": {"num": [float(x) for x in nd], "den": [float(x) for x in dd], "method": method,
                    "num_cond": zcond[0], "den_cond": zcond[1]},
            "tustin": {"num": [float(x) for x in tn], "den": [float(x) for x in td],
                       "num_cond": tcond[0], "den_cond": tcond[1]},
        })
    out = {
        "generator": {
            "script": "tests/reference/c2d_exact.py",
            "command": "bench/.venv/bin/python tests/reference/c2d_exact.py",
            "precision": "mpmath, 50 significant digits",
            "mpmath": mp.__version__,
            "seed": SEED,
        },
        "conventions": "descending powers; discrete denominators monic; num and den are the continuous model as doubles, taken as exact",
        "cases": rows,
    }
    path = Path(__file__).with_name("c2d_exact.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}: {len(rows)} cases")


if __name__ == "__main__":
    main()
