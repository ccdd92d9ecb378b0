#!/usr/bin/env python3
"""Reads a recording's three files with readers that share no code with Loopbook, and writes
the same ScopeData again with scipy.

    read_back.py DIR

DIR holds run.csv, run.json and run.mat, written by loopbook-recording. Prints one JSON object
on stdout with what each reader found, every float as the integer of its IEEE-754 bits (so
that the Rust side compares them exactly, NaN aside):

- "mat": scipy.io.loadmat, both as numpy arrays (shapes, dtypes) and with simplify_cells=True
  (the nested LoopbookMeta struct as dicts);
- "json": Python's json module;
- "csv": Python's csv module on the lines that do not start with '#', and the '#' lines;

and writes DIR/scipy.mat and DIR/scipy-compressed.mat with scipy.io.savemat from what loadmat
read (ScopeData and LoopbookMeta), which the Rust side reads back.

Run by crates/recording/tests/independent.rs with the venv of bench/ (scipy 1.17.1, numpy).
"""

import csv
import json
import math
import struct
import sys
from pathlib import Path

import numpy as np
import scipy
import scipy.io


def bits(x):
    """The IEEE-754 bits of a float, or None for NaN (a missing value)."""
    x = float(x)
    if math.isnan(x):
        return None
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def tree(value):
    """A loadmat(simplify_cells=True) value (or a json value) with floats as bits."""
    if isinstance(value, dict):
        return {k: tree(v) for k, v in value.items()}
    if isinstance(value, str):
        return {"text": value}
    if isinstance(value, (bool, np.bool_)):
        raise TypeError("no booleans in a recording")
    if isinstance(value, (int, float, np.floating, np.integer)):
        return {"bits": bits(value)}
    if isinstance(value, np.ndarray) and value.size == 1:
        return tree(value.item())
    raise TypeError(f"unexpected {type(value)}: {value!r}")


def read_mat(path):
    raw = scipy.io.loadmat(path)  # numpy arrays, as MATLAB's shapes
    scope = raw["ScopeData"][0, 0]
    signals = scope["signals"][0, 0]
    time = scope["time"]
    values = signals["values"]
    labels = [str(c[0]) for c in signals["label"][0]]
    simple = scipy.io.loadmat(path, simplify_cells=True)
    meta = simple["LoopbookMeta"]
    return {
        "variables": sorted(k for k in raw if not k.startswith("__")),
        "header": raw["__header__"].decode("ascii", "replace"),
        "time_shape": list(time.shape),
        "time_dtype": str(time.dtype),
        "values_shape": list(values.shape),
        "values_dtype": str(values.dtype),
        "dimensions": float(signals["dimensions"][0, 0]),
        "labels": labels,
        "labels_simple": list(simple["ScopeData"]["signals"]["label"]),
        "title": str(simple["ScopeData"]["signals"]["title"]),
        "plot_style_shape": list(signals["plotStyle"].shape),
        "block_name": str(scope["blockName"][0]),
        "time": [bits(x) for x in time[:, 0]],
        "values": [[bits(x) for x in values[:, j]] for j in range(values.shape[1])],
        "meta": tree(meta),
    }


def read_json(path):
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    columns = []
    for name, column in doc["columns"].items():  # dicts keep the file's order
        if name == "count":
            assert all(isinstance(c, int) for c in column), "counts are JSON integers"
            columns.append({"name": name, "ints": column})
        else:
            columns.append({"name": name, "bits": [None if x is None else bits(x) for x in column]})
    return {"format": doc["format"], "version": doc["version"], "meta": tree(doc["meta"]), "columns": columns}


def read_csv(path):
    with open(path, encoding="utf-8", newline="") as f:
        lines = f.read().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))
    header, data = rows[0], rows[1:]
    columns = []
    for j, name in enumerate(header):
        cells = [row[j] for row in data]
        if name == "count":
            columns.append({"name": name, "ints": [int(c) for c in cells]})
        else:
            columns.append({"name": name, "bits": [None if c == "" else bits(float(c)) for c in cells]})
    return {"comments": comments, "columns": columns}


def resave(src, folder):
    """scipy's own writer: the structs as loadmat gives them, saved again."""
    m = scipy.io.loadmat(src)
    variables = {"ScopeData": m["ScopeData"], "LoopbookMeta": m["LoopbookMeta"]}
    scipy.io.savemat(folder / "scipy.mat", variables)
    scipy.io.savemat(folder / "scipy-compressed.mat", variables, do_compression=True)


def main():
    folder = Path(sys.argv[1])
    report = {
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "mat": read_mat(folder / "run.mat"),
        "json": read_json(folder / "run.json"),
        "csv": read_csv(folder / "run.csv"),
    }
    resave(folder / "run.mat", folder)
    json.dump(report, sys.stdout)


if __name__ == "__main__":
    main()
