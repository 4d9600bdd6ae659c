#!/usr/bin/env python3
"""Prints the size and the write / read times of the native capture file (H once, chunked, shuffle +
deflate; docs/formats.md) for the real exit sign (LCT .mat, exact counts: uint32 H) and a simulated capture
(expected counts: float32 H), medians of --repeat runs. With --legacy-umbra (a build of Umbra before the
tal-compatible file, e.g. main's), also the format-1 file that build writes (uncompressed, counts stored
twice) and how long this build takes to read it.

PYTHONPATH=build/python /usr/bin/python3 bench/formats/native_file_size.py [--mat PATH] [--repeat N]
    [--legacy-umbra PATH/TO/OLD/umbra]"""
import argparse
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

import umbra

ROOT = pathlib.Path(__file__).resolve().parents[2]


def timed(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def report(name, path, write_s, repeat, source_mb=None):
    read_s, back = timed(lambda: umbra.read_capture(str(path)), repeat)
    mb = os.path.getsize(path) / 1e6
    h_mb = back.H.nbytes / 1e6
    extra = f", source {source_mb:.1f} MB" if source_mb else ""
    write = f"write {write_s:.3f} s, " if write_s is not None else ""
    print(f"{name}: {mb:.2f} MB on disk for {h_mb:.1f} MB of float32 H{extra}; {write}read {read_s:.3f} s "
          f"(median of {repeat})")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--mat", default=str(ROOT.parent / "shared/data/lct/data_exit_sign.mat"))
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--legacy-umbra", default="")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        if pathlib.Path(a.mat).is_file():
            c = umbra.read_capture(a.mat)
            native = tmp / "exit_sign.h5"
            write_s, _ = timed(lambda: c.write(str(native)), a.repeat)
            report("exit sign, native (uint32 counts)", native, write_s, a.repeat, os.path.getsize(a.mat) / 1e6)
            if a.legacy_umbra:
                legacy = tmp / "exit_sign_format1.h5"
                subprocess.run([a.legacy_umbra, "convert", a.mat, str(legacy)], check=True, stdout=subprocess.DEVNULL)
                report("exit sign, format 1 by --legacy-umbra (read by this build)", legacy, None, a.repeat)
        else:
            print(f"{a.mat} not found: the exit sign is left out")
        sim = umbra.simulate(scene="builtin:T", grid=(32, 32), bins=512, bin_width_ps=16.0, photons=1e5, seed=1,
                             noiseless=True)
        path = tmp / "simulated.h5"
        write_s, _ = timed(lambda: sim.write(str(path)), a.repeat)
        report("simulated T 32 x 32 x 512, noiseless (float32 expected counts)", path, write_s, a.repeat)
        counts = umbra.simulate(scene="builtin:T", grid=(32, 32), bins=512, bin_width_ps=16.0, photons=1e5, seed=1)
        path = tmp / "simulated_counts.h5"
        write_s, _ = timed(lambda: counts.write(str(path)), a.repeat)
        report("simulated T 32 x 32 x 512, 1e5 photons (uint32 counts)", path, write_s, a.repeat)


if __name__ == "__main__":
    main()
