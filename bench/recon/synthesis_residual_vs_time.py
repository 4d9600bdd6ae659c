#!/usr/bin/python3
"""Where a synthesis fit of an LCT capture misses the data: observed and predicted counts summed over all
scan points in windows of time relative to each point's first return (the first bin above a quarter of its
peak), and the level before the first returns (docs/synthesis.md, Real data).

Usage: bench/recon/synthesis_residual_vs_time.py CAPTURE.h5 RECON_DIR/predicted.h5 [DOWNSAMPLE] [GATE_M]
CAPTURE.h5 is `umbra convert` of the .mat (native bins); the prediction is on the fit's time axis
(DOWNSAMPLE native bins per bin, default 4; bins ending before GATE_M of path, default 0.72, are left out).
"""
import sys

import h5py
import numpy as np

capture, predicted = sys.argv[1], sys.argv[2]
ds = int(sys.argv[3]) if len(sys.argv) > 3 else 4
gate_m = float(sys.argv[4]) if len(sys.argv) > 4 else 0.72
obs = h5py.File(capture, "r")
H = obs["H"][:].astype(float)
T = H.shape[0] // ds * ds
Y = H[:T].reshape(T // ds, ds, *H.shape[1:]).sum(1)
M = h5py.File(predicted, "r")["H"][:].astype(float)
if M.shape != Y.shape:
    sys.exit(f"{predicted}: shape {M.shape} does not match the capture summed by {ds}: {Y.shape}")
bin_m = float(obs["delta_t"][()]) * ds
t = np.arange(Y.shape[0]).reshape(-1, *([1] * (Y.ndim - 1)))
used = (t + 1) * bin_m >= gate_m
Y = np.where(used, Y, 0)
M = np.where(used, M, 0)
first = np.argmax(Y >= 0.25 * Y.max(0, keepdims=True), axis=0)
rel = t - first[None]
pre = used & (rel < -10)
print(f"before the first returns (up to 10 bins before them): data {Y[pre].mean():.3f}, "
      f"model {M[pre].mean():.3f} counts per bin ({pre.sum()} bins)")
print("bins after the first return | data | model | (data - model) / model")
for a, b in [(-40, -10), (-10, -3), (-3, 0), (0, 3), (3, 6), (6, 10), (10, 15), (15, 20), (20, 30),
             (30, 45), (45, 60), (60, 90), (90, 150)]:
    m = used & (rel >= a) & (rel < b)
    y, mu = Y[m].sum(), M[m].sum()
    print(f"[{a:4d}, {b:4d}) | {y:10.0f} | {mu:10.0f} | {(y - mu) / max(mu, 1e-9):+.3f}")
