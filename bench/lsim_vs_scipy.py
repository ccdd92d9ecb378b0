#!/usr/bin/env python3
"""sim-core lsim against scipy.signal.lsim, in one run. Started by bench/lsim_vs_scipy.sh.

1. Library: sim-core's `lsim` (through crates/sim-core/examples/lsim_timing.rs) and
   scipy.signal.lsim on the same 2-state system and the same 1e6-sample sine input, both with
   first-order hold; prints ns/sample for each and the ratio (goal: >= 500x).
2. Whole process: the `loopbook lsim` CLI on a 1e6-row CSV against bench/lsim_cli_equivalent.py
   (numpy + scipy) reading the same CSV and writing the same JSON; prints the ratio of wall-clock
   times (goal: >= 20x). Skipped when the CLI binary does not exist.

System: 2.42/((0.0705 s + 1)(0.05 s + 1)) (the HexaMotor plant with the sensor lag),
dt = 1e-4 s, u = sin(2 pi 5 t). Each figure is the best of several runs.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy
import scipy.signal as sig

NUM = [2.42]
DEN = [0.0705 * 0.05, 0.0705 + 0.05, 1.0]
EXPR = "2.42/((0.0705*s+1)*(0.05*s+1))"
DT = 1e-4


def best_of(runs, f):
    best = math.inf
    out = None
    for _ in range(runs):
        start = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - start)
    return best, out


def library(args, root):
    n = args.samples
    example = Path(args.target_dir) / "release" / "examples" / "lsim_timing"
    if not example.exists():
        sys.exit(f"error: {example} is missing; run bench/lsim_vs_scipy.sh (it builds it)")
    rust = json.loads(subprocess.run([str(example), str(n), str(args.rust_reps)], check=True,
                                     capture_output=True, text=True).stdout)

    t = np.arange(n) * DT
    u = np.sin(2.0 * np.pi * 5.0 * t)
    secs, (_, y, _) = best_of(args.scipy_reps, lambda: sig.lsim((NUM, DEN), u, t, interp=True))
    scipy_ns = secs * 1e9 / n

    # The same computation on both sides: compare the last sample and the sum.
    agree_last = abs(y[-1] - rust["y_last"]) <= 1e-6 * np.max(np.abs(y))
    agree_sum = abs(np.sum(y) - rust["y_sum"]) <= 1e-6 * np.sum(np.abs(y))

    print(f"system: {EXPR}, dt = {DT} s, {n} samples of sin(2*pi*5*t), first-order hold")
    print(f"  sim-core lsim()            {rust['lsim_ns_per_sample']:10.2f} ns/sample  "
          f"(best of {args.rust_reps}; includes checks, expm, allocation)")
    print(f"  sim-core lsim_owned()      {rust['lsim_owned_ns_per_sample']:10.2f} ns/sample  "
          f"(the same, handed its time vector instead of copying it, as the CLI calls it)")
    print(f"  sim-core recurrence only   {rust['loop_ns_per_sample']:10.2f} ns/sample  "
          f"(Simulator::run_into, reused buffer)")
    print(f"  scipy.signal.lsim          {scipy_ns:10.2f} ns/sample  "
          f"(best of {args.scipy_reps}; scipy {scipy.__version__}, numpy {np.__version__})")
    ratio = scipy_ns / rust["lsim_ns_per_sample"]
    print(f"  ratio scipy / sim-core lsim: {ratio:.0f}x   (goal >= 500x, i.e. <= "
          f"{scipy_ns / 500:.2f} ns/sample here)")
    print(f"  ratio scipy / lsim_owned:    {scipy_ns / rust['lsim_owned_ns_per_sample']:.0f}x")
    print(f"  ratio scipy / recurrence:    {scipy_ns / rust['loop_ns_per_sample']:.0f}x")
    print(f"  outputs agree (last sample, sum, 1e-6): {agree_last and agree_sum}")
    return agree_last and agree_sum


def whole_process(args, root):
    cli = Path(args.target_dir) / "release" / "loopbook"
    if not cli.exists():
        print(f"\nwhole process: skipped, {cli} does not exist "
              "(cargo build --release -p loopbook-cli)")
        return True
    n = args.samples
    with tempfile.TemporaryDirectory(prefix="loopbook-bench-") as tmp:
        tmp = Path(tmp)
        csv = tmp / "input.csv"
        t = np.arange(n) * DT
        u = np.sin(2.0 * np.pi * 5.0 * t)
        with open(csv, "w") as f:
            f.write("t,u\n")
            np.savetxt(f, np.column_stack([t, u]), delimiter=",", fmt="%.17g")
        out_cli, out_py = tmp / "cli.json", tmp / "py.json"
        cli_cmd = [str(cli), "lsim", EXPR, "--input", str(csv)]
        py_cmd = [sys.executable, str(root / "bench" / "lsim_cli_equivalent.py"), str(csv),
                  "--num", ",".join(map(repr, NUM)), "--den", ",".join(map(repr, DEN))]

        def run(cmd, out):
            with open(out, "w") as f:
                subprocess.run(cmd, check=True, stdout=f)

        cli_s, _ = best_of(args.process_reps, lambda: run(cli_cmd, out_cli))
        py_s, _ = best_of(args.process_reps, lambda: run(py_cmd, out_py))
        a, b = json.loads(out_cli.read_text()), json.loads(out_py.read_text())
        ya, yb = np.asarray(a["y"]), np.asarray(b["y"])
        same = (len(a["t"]) == len(b["t"]) == n and ya.shape == yb.shape
                and np.max(np.abs(ya - yb)) <= 1e-6 * np.max(np.abs(yb)))
        size = csv.stat().st_size / 1e6
        print(f"\nwhole process: {n}-row CSV ({size:.1f} MB) -> JSON on stdout, best of "
              f"{args.process_reps}")
        print(f"  loopbook lsim                        {cli_s:8.3f} s")
        print(f"  python + numpy.loadtxt + scipy lsim  {py_s:8.3f} s")
        print(f"  ratio: {py_s / cli_s:.1f}x   (goal >= 20x)")
        print(f"  outputs agree (t identical length, y to 1e-6): {bool(same)}")
        return bool(same)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--target-dir", default=os.environ.get("CARGO_TARGET_DIR", "target"))
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--rust-reps", type=int, default=7)
    ap.add_argument("--scipy-reps", type=int, default=3)
    ap.add_argument("--process-reps", type=int, default=3)
    args = ap.parse_args()
    root = Path(__file__).resolve().parent.parent
    ok = library(args, root)
    ok = whole_process(args, root) and ok
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
