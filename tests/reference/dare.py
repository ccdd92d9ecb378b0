#!/usr/bin/env python3
"""References for sim-core's discrete algebraic Riccati equation (sim_core::estimate::dare).

Writes tests/reference/dare.json, which tests/tests/estimate.rs checks `dare` against: each case
is scipy.linalg.solve_discrete_are(a, b, q, r):
- the tilt filter of an IMU in the gimbal thesis (003): angle and gyro bias, dt = 5 ms,
  Q = diag(0.001, 0.003)·dt, R = 0.03, in the filter's form (a = Aᵀ, b = Cᵀ);
- an unstable third-order plant with one input (a control design);
- a lightly damped two-mass plant with two inputs and cross-weighted costs.

Run from the repository root (needs numpy and scipy, e.g. in bench/.venv):
    bench/.venv/bin/python tests/reference/dare.py
"""

import json
from pathlib import Path

import numpy as np
import scipy
from scipy.linalg import solve_discrete_are

OUT = Path(__file__).with_name("dare.json")


def cases():
    dt = 0.005
    a_imu = np.array([[1.0, -dt], [0.0, 1.0]])
    c_imu = np.array([[1.0, 0.0]])
    yield "imu_filter", a_imu.T, c_imu.T, np.diag([0.001, 0.003]) * dt, np.array([[0.03]])
    a3 = np.array([[1.2, 0.3, 0.0], [0.0, 0.9, 0.5], [0.1, 0.0, 0.7]])
    b3 = np.array([[0.0], [0.0], [1.0]])
    yield "unstable_third_order", a3, b3, np.diag([1.0, 0.5, 0.1]), np.array([[0.2]])
    a4 = np.array(
        [
            [1.0, 0.01, 0.0, 0.0],
            [-0.2, 0.995, 0.2, 0.0],
            [0.0, 0.0, 1.0, 0.01],
            [0.1, 0.0, -0.1, 0.998],
        ]
    )
    b4 = np.array([[0.0, 0.0], [0.01, 0.0], [0.0, 0.0], [0.0, 0.02]])
    q4 = np.array([[2.0, 0.1, 0.0, 0.0], [0.1, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.2], [0.0, 0.0, 0.2, 0.5]])
    r4 = np.array([[0.5, 0.1], [0.1, 0.3]])
    yield "two_mass_two_inputs", a4, b4, q4, r4


def main():
    out = []
    for name, a, b, q, r in cases():
        x = solve_discrete_are(a, b, q, r)
        out.append({"name": name, "a": a.tolist(), "b": b.tolist(), "q": q.tolist(), "r": r.tolist(), "x": x.tolist()})
    OUT.write_text(
        json.dumps({"source": f"scipy {scipy.__version__} scipy.linalg.solve_discrete_are (tests/reference/dare.py)", "cases": out}, indent=1)
        + "\n"
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
