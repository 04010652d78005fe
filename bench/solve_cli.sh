#!/bin/sh
# `standcal solve` as a whole process on 1,000 positions (issue 15: at most 5 ms wall, the
# lower quartile of 15 runs): process start, mapping and parsing positions.csv, both triads
# (nonlinear) and result.json on stdout. The file comes from the independent numpy generator
# (tests/tools/gen_positions.py, seeded): 500 static rows and 500 rate steps, MEMS-size
# errors, noisy means with *_std. `standcal --help` is timed the same way: process start alone.
# Usage: bench/solve_cli.sh [BUILD_DIR] [RUNS]     (default build, 15)
set -eu
build=${1:-build}
runs=${2:-15}
here=$(dirname "$0")
data="$build/bench_data/positions_1000.csv"
mkdir -p "$build/bench_data"
[ -f "$data" ] || /usr/bin/python3 "$here/../tests/tools/gen_positions.py" "$data" --mems --rows 500 \
  --seed 3 >/dev/null
rows=$(($(grep -vc '^#' "$data") - 1))
/usr/bin/python3 - "$build/tools/standcal" "$data" "$runs" "$rows" <<'PY'
import os, subprocess, sys, time, statistics
exe, data, runs, rows = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]

def quartile(xs):
    return statistics.quantiles(xs, n=4, method="inclusive")[0]

def measure(cmd):
    """Wall and CPU (user + sys of the child, from wait4) in ms, per run, after 3 warm-ups."""
    devnull = open(os.devnull, "w")
    wall, cpu = [], []
    for i in range(runs + 3):
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=devnull)
        _, status, ru = os.wait4(p.pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit("%s failed" % cmd)
        if i >= 3:
            wall.append((time.perf_counter() - t0) * 1e3)
            cpu.append((ru.ru_utime + ru.ru_stime) * 1e3)
    return wall, cpu

for what, cmd in (("standcal solve, %s rows" % rows, [exe, "solve", data, "--latitude", "50.45", "--json", "-"]),
                  ("standcal --help (process start)", [exe, "--help"])):
    wall, cpu = measure(cmd)
    print("%-32s %d runs: wall lower quartile %.2f ms, median %.2f ms, min %.2f ms; "
          "CPU median %.2f ms" % (what, runs, quartile(wall), statistics.median(wall), min(wall),
                                  statistics.median(cpu)))
print("load average: %s" % open("/proc/loadavg").read().split()[0])
PY
