#!/bin/sh
# `standcal allan` against a NumPy overlapping ADEV of the same file, in the same run: wall
# and CPU time, peak RSS (Debian's /usr/bin/time -v), the ratio, and whether the two agree.
# The file: 10⁷ samples × 7 columns (t, six channels: white noise plus a random walk, one
# channel offset by 9.81), float64 NPY of 560 MB, written once by numpy (seeded). The NumPy
# baseline is bench/oadev_numpy.py (allantools' form; --variant buffered: the same with out=
# buffers). Runs alternate A B A B … so that drift of a shared machine hits both alike.
# Usage: bench/allan_vs_numpy.sh [BUILD_DIR] [ROWS] [RUNS] [VARIANT]
#        (default build, 10000000, 5, plain)
set -eu
build=${1:-build}
rows=${2:-10000000}
runs=${3:-5}
variant=${4:-plain}
here=$(dirname "$0")
data="$build/bench_data/allan_${rows}.npy"
mkdir -p "$build/bench_data"
if [ ! -f "$data" ]; then
  /usr/bin/python3 - "$data" "$rows" <<'PY'
import sys, numpy as np
path, n = sys.argv[1], int(sys.argv[2])
rng = np.random.default_rng(7)
fs = 1000.0
a = np.empty((n, 7))
a[:, 0] = np.arange(n) / fs
for c in range(1, 7):
    a[:, c] = rng.normal(0, 1e-3 * np.sqrt(fs), n) + np.cumsum(rng.normal(0, 1e-4 / np.sqrt(fs), n))
a[:, 3] += 9.81
np.save(path, a)
PY
fi
cat "$data" >/dev/null  # page cache warm: measure the computation, not the disk
/usr/bin/python3 - "$build/tools/standcal" "$data" "$runs" "$variant" "$here/oadev_numpy.py" <<'PY'
import json, os, statistics, subprocess, sys, tempfile
exe, data, runs, variant, baseline = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
tmp = tempfile.mkdtemp(prefix="allan-bench-")
ours_json, np_json = os.path.join(tmp, "standcal.json"), os.path.join(tmp, "numpy.json")

def timed(cmd):
    """wall s, user+sys s, peak RSS KiB of one run, from /usr/bin/time -v."""
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("%s failed: %s" % (cmd, p.stderr[-2000:]))
    f = {}
    for line in p.stderr.splitlines():
        k, _, v = line.strip().partition(": ")
        f[k] = v
    m, s = f["Elapsed (wall clock) time (h:mm:ss or m:ss)"].rsplit(":", 1)
    wall = float(m.split(":")[-1]) * 60 + float(s)
    cpu = float(f["User time (seconds)"]) + float(f["System time (seconds)"])
    return wall, cpu, int(f["Maximum resident set size (kbytes)"])

ours, base = [], []
for _ in range(runs):
    ours.append(timed([exe, "allan", data, "--json", ours_json]))
    base.append(timed(["/usr/bin/python3", baseline, data, "--variant", variant, "--json", np_json]))
a = json.load(open(ours_json))["channels"]
b = json.load(open(np_json))
worst = max(abs(x - y) / y for c in b for x, y in zip(b[c]["adev"], a[c]["adev"]))
size_kib = os.path.getsize(data) / 1024
med = lambda xs, i: statistics.median(x[i] for x in xs)
print("file %s: %.0f MiB; %d runs each, alternating" % (data, size_kib / 1024, runs))
for name, xs in (("standcal allan", ours), ("numpy oadev (%s)" % variant, base)):
    print("%-24s wall median %.3f s (min %.3f), cpu median %.3f s, peak RSS median %.0f MiB (%.2f x input)"
          % (name, med(xs, 0), min(x[0] for x in xs), med(xs, 1), med(xs, 2) / 1024, med(xs, 2) / size_kib))
ratios = sorted(y[0] / x[0] for x, y in zip(ours, base))
print("wall ratio numpy/standcal: median %.1f (pairs %s)" % (statistics.median(ratios),
      " ".join("%.1f" % r for r in ratios)))
print("largest relative difference of the ADEV, numpy vs standcal: %.1e" % worst)
print("load average: %s" % open("/proc/loadavg").read().split()[0])
sys.exit(0 if worst < 1e-9 else 1)
PY
