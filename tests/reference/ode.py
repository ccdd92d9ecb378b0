#!/usr/bin/env python3
"""References for sim-core's ODE integrators (sim_core::ode) on smooth nonlinear systems.

Writes tests/reference/ode.json, which tests/tests/ode.rs checks `Dopri5` (rtol 1e-10) against
to 1e-6 relative. Each case is solved by scipy.integrate.solve_ivp with its order-8 method
DOP853 at rtol 1e-13, atol 1e-14, and sampled at the listed times from its dense output:
- a damped pendulum swung far from the bottom (sin θ, not θ);
- the Van der Pol oscillator, mu = 1;
- the ball on a beam tilted as alpha(t) = 0.05 sin(2t), the nonlinear equation
  (J/R^2 + m) r'' + m g sin(alpha) - m r alpha'^2 = 0 with the ball of 004 (m = 0.111 kg,
  R = 0.015 m, J = (2/5) m R^2);
- a DC motor with current as a state, viscous friction and a smooth Coulomb friction
  Tc tanh(w / 0.5 rad/s), with the gimbal motor figures of 003 (R 2.6 ohm, L 8.6e-5 H,
  Ke = Kt = 3.1e-4 V s/rad, J 1e-7 kg m^2, b 5.3e-7 N m s, Tc 3.3e-5 N m) driven at 1.5 V.

Run from the repository root (needs numpy and scipy, e.g. in bench/.venv):
    bench/.venv/bin/python tests/reference/ode.py
"""

import json
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp

OUT = Path(__file__).with_name("ode.json")


def pendulum(t, x):
    g_over_l, c = 9.81, 0.1
    return [x[1], -g_over_l * np.sin(x[0]) - c * x[1]]


def van_der_pol(t, x):
    mu = 1.0
    return [x[1], mu * (1.0 - x[0] ** 2) * x[1] - x[0]]


def ball_beam(t, x):
    m, r_ball, g = 0.111, 0.015, 9.81
    j = 0.4 * m * r_ball**2
    alpha = 0.05 * np.sin(2.0 * t)
    alpha_dot = 0.1 * np.cos(2.0 * t)
    r, v = x
    return [v, (m * r * alpha_dot**2 - m * g * np.sin(alpha)) / (j / r_ball**2 + m)]


def motor(t, x):
    r, l, ke, j, b, tc, v = 2.6, 8.6e-5, 3.1e-4, 1e-7, 5.3e-7, 3.3e-5, 1.5
    i, w = x
    return [(v - r * i - ke * w) / l, (ke * i - b * w - tc * np.tanh(w / 0.5)) / j]


CASES = [
    ("pendulum", pendulum, [2.5, 0.0], 10.0, 101),
    ("van_der_pol", van_der_pol, [2.0, 0.0], 20.0, 201),
    ("ball_beam", ball_beam, [0.1, 0.0], 3.0, 61),
    ("motor", motor, [0.0, 0.0], 0.2, 81),
]


def main():
    cases = []
    for name, f, x0, t_end, n in CASES:
        t = np.linspace(0.0, t_end, n)
        sol = solve_ivp(f, (0.0, t_end), x0, method="DOP853", rtol=1e-13, atol=1e-14, t_eval=t)
        assert sol.success, sol.message
        cases.append({"name": name, "x0": x0, "t": t.tolist(), "x": sol.y.T.tolist()})
    OUT.write_text(
        json.dumps(
            {
                "source": f"scipy {scipy.__version__} solve_ivp DOP853 rtol 1e-13 atol 1e-14 (tests/reference/ode.py)",
                "cases": cases,
            },
            indent=1,
        )
        + "\n"
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
