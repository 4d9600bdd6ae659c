#!/usr/bin/env python3
"""Prints what the Python module costs over the CLI on a real capture: reading it and reconstructing it
(lct, the settings of docs/reconstruction.md) from Python and with `umbra reconstruct`, alternated, medians
of --repeat runs; and the price of Capture.H (a view) against a copy of the same array.

PYTHONPATH=build/python /usr/bin/python3 bench/python/python_vs_cli.py [CAPTURE] [--repeat N]"""
import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time

import numpy as np

import umbra

ROOT = pathlib.Path(__file__).resolve().parents[2]
OPTIONS = dict(downsample=4, gate=0.72, volume=(-0.4, 0.4, -0.4, 0.4, 0.5, 1.1), threads=2)
FLAGS = ["--downsample", "4", "--gate", "0.72", "--volume", "-0.4,0.4,-0.4,0.4,0.5,1.1", "--threads", "2"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("capture", nargs="?", default=str(ROOT.parent / "shared/data/lct/data_exit_sign.mat"))
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--umbra", default=str(ROOT / "build/tools/umbra"))
    a = p.parse_args()
    py_read, py_recon, cli_read, cli_recon = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            c = umbra.read_capture(a.capture)
            t1 = time.perf_counter()
            umbra.reconstruct(c, method="lct", **OPTIONS)
            t2 = time.perf_counter()
            py_read.append(t1 - t0)
            py_recon.append(t2 - t1)
            out = subprocess.run([a.umbra, "reconstruct", "--method", "lct", "--in", a.capture, "--out",
                                  f"{tmp}/r", *FLAGS, "--json", "--force"], check=True, capture_output=True, text=True)
            report = json.loads((pathlib.Path(tmp) / "r" / "report.json").read_text())
            cli_read.append(report["timings_s"]["read"])
            cli_recon.append(json.loads(out.stdout)["reconstruct_s"])
    med = statistics.median
    print(f"{a.capture}: H {c.H.shape}, {a.repeat} alternated runs, medians")
    print(f"read_capture    python {med(py_read):.3f} s   cli {med(cli_read):.3f} s")
    print(f"reconstruct lct python {med(py_recon):.3f} s   cli {med(cli_recon):.3f} s")
    n = 1000
    t0 = time.perf_counter()
    for _ in range(n):
        c.H
    view_s = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    np.array(c.H)
    copy_s = time.perf_counter() - t0
    print(f"Capture.H (view) {view_s * 1e6:.1f} us; np.array(Capture.H) (copy of {c.H.nbytes / 1e6:.0f} MB) "
          f"{copy_s * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
