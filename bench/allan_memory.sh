#!/bin/sh
# End-to-end time and peak memory of `standcal allan` on 10⁷ samples × 7 columns (SPEC §10:
# under 1 s and under twice the input). numpy writes the file (seeded) once.
# Usage: bench/allan_memory.sh [BUILD_DIR] [ROWS]     (default build-noise, 10000000)
set -eu
build=${1:-build-noise}
rows=${2:-10000000}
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
size_kb=$(( $(stat -c %s "$data") / 1024 ))
cat "$data" >/dev/null  # page cache warm: measure the computation, not the disk
log=$(mktemp)
/usr/bin/time -v "$build/tools/standcal" allan "$data" --json "$build/bench_data/allan.json" \
  >/dev/null 2>"$log"
rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$log")
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$log")
user=$(awk -F': ' '/User time/ {print $2}' "$log")
sys=$(awk -F': ' '/System time/ {print $2}' "$log")
rm -f "$log"
echo "rows=$rows input=${size_kb} KiB wall=$wall user=${user}s sys=${sys}s peak_rss=${rss_kb} KiB" \
  "rss/input=$(awk -v a="$rss_kb" -v b="$size_kb" 'BEGIN {printf "%.2f", a/b}')" \
  "load=$(cut -d' ' -f1 /proc/loadavg)"
[ "$rss_kb" -lt $((2 * size_kb)) ] || { echo "peak memory over twice the input" >&2; exit 1; }
