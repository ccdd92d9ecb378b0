#!/usr/bin/env python3
"""What `loopbook lsim EXPR --input FILE.csv` does, written with numpy and scipy.

Reads a CSV with the header `t,u`, simulates the transfer function given by --num/--den
(descending powers) with scipy.signal.lsim (first-order hold, as the CLI's default), and writes
{"t": [...], "y": [...]} to stdout. bench/lsim_vs_scipy.sh times this script against the CLI as
whole processes.
"""

import argparse
import json
import sys

import numpy as np
import scipy.signal as sig


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--num", required=True, help="numerator, comma-separated, descending powers")
    ap.add_argument("--den", required=True, help="denominator, comma-separated, descending powers")
    args = ap.parse_args()
    num = [float(x) for x in args.num.split(",")]
    den = [float(x) for x in args.den.split(",")]
    data = np.loadtxt(args.csv, delimiter=",", skiprows=1, ndmin=2)
    t, u = data[:, 0], data[:, 1]
    _, y, _ = sig.lsim((num, den), u, t, interp=True)
    json.dump({"t": t.tolist(), "y": np.asarray(y).tolist()}, sys.stdout, separators=(",", ":"))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
