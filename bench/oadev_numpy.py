#!/usr/bin/python3
"""Overlapping Allan deviation of the six channels of a raw-samples NPY file, in NumPy: the
baseline `standcal allan` is measured against (docs/performance.md).

Written as a NumPy user writes it, like allantools' oadev: the phase by one cumulative sum
per channel, then for every averaging factor m of the same tau set as standcal allan
(m = 1, 2, 4, ... <= N/4) the second difference of the phase over the whole record,
vectorised, and its sum of squares.

  --variant plain    d = x[2m:] - 2*x[m:-m] + x[:-2m]; np.dot(d, d)   (allantools' form)
  --variant buffered the same into one preallocated buffer with out= (no temporaries)

Prints one line: samples, tau count, seconds of the computation (load included), and with
--json OUT the curves ({"gyro_x": {"tau": [...], "adev": [...]}, ...}) for a comparison."""
import argparse
import json
import time

import numpy as np

CHANNELS = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]


def oadev_plain(y, ms):
    x = np.concatenate(([0.0], np.cumsum(y - y[:65536].mean())))  # phase, sample units
    out = []
    for m in ms:
        d = x[2 * m:] - 2.0 * x[m:-m] + x[:-2 * m]
        out.append(np.sqrt(np.dot(d, d) / (2.0 * m * m * d.size)))
    return out


def oadev_buffered(y, ms):
    n = y.size
    x = np.empty(n + 1)
    x[0] = 0.0
    np.cumsum(y - y[:65536].mean(), out=x[1:])
    buf = np.empty(n + 1)
    out = []
    for m in ms:
        k = n + 1 - 2 * m
        d = buf[:k]
        np.subtract(x[2 * m:], x[m:n + 1 - m], out=d)
        np.subtract(d, x[m:n + 1 - m], out=d)
        np.add(d, x[:k], out=d)
        out.append(np.sqrt(np.dot(d, d) / (2.0 * m * m * k)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("samples")
    ap.add_argument("--variant", choices=["plain", "buffered"], default="plain")
    ap.add_argument("--json")
    a = ap.parse_args()
    t0 = time.perf_counter()
    table = np.load(a.samples, mmap_mode="r")
    n = table.shape[0]
    rate = (n - 1) / (table[-1, 0] - table[0, 0])
    ms, m = [], 1
    while m <= n // 4:
        ms.append(m)
        m *= 2
    f = oadev_plain if a.variant == "plain" else oadev_buffered
    curves = {}
    for c, name in enumerate(CHANNELS, start=1):
        adev = f(np.ascontiguousarray(table[:, c]), ms)
        curves[name] = {"tau": [mm / rate for mm in ms], "adev": adev}
    dt = time.perf_counter() - t0
    print("numpy oadev (%s): %d samples x 6 channels, %d taus: %.3f s" % (a.variant, n, len(ms), dt))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(curves, fh)


if __name__ == "__main__":
    main()
