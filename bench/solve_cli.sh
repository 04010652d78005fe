#!/bin/sh
# End-to-end wall time of the `standcal solve` binary on a 1,000-row positions.csv (SPEC §10:
# under 10 ms), process start, parse, both triads (nonlinear) and result.json on stdout
# included. The file comes from the independent numpy generator (tests/tools/gen_positions.py,
# seeded): 500 static rows and 500 rate steps, MEMS-size errors, noisy means with *_std.
# Usage: bench/solve_cli.sh [BUILD_DIR] [RUNS]     (default build-core-release, 200)
set -eu
build=${1:-build-core-release}
runs=${2:-200}
here=$(dirname "$0")
data="$build/bench_data/positions_1000.csv"
mkdir -p "$build/bench_data"
[ -f "$data" ] || /usr/bin/python3 "$here/../tests/tools/gen_positions.py" "$data" --mems --rows 500 \
  --seed 3 >/dev/null
rows=$(($(grep -vc '^#' "$data") - 1))
/usr/bin/python3 - "$build/tools/standcal" "$data" "$runs" "$rows" <<'PY'
import os, subprocess, sys, time, statistics
exe, data, runs, rows = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]

def measure(cmd):
    """Wall time and CPU time (user + sys of the child, from wait4) in ms, per run."""
    wall, cpu = [], []
    devnull = open(os.devnull, "w")
    for _ in range(runs):
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=devnull)
        _, status, ru = os.wait4(p.pid, 0)
        wall.append((time.perf_counter() - t0) * 1e3)
        cpu.append((ru.ru_utime + ru.ru_stime) * 1e3)
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit("%s failed" % cmd)
    return statistics.median(wall), min(wall), statistics.median(cpu), min(cpu)

solve = [exe, "solve", data, "--latitude", "50.45", "--json", "-"]
subprocess.run(solve, check=True, capture_output=True)  # warm the page cache
w, wmin, c, cmin = measure(solve)
print("standcal solve, %s rows, %d runs: wall median %.2f ms (min %.2f), CPU user+sys median %.2f ms (min %.2f)"
      % (rows, runs, w, wmin, c, cmin))
w, wmin, c, cmin = measure([exe, "--help"])
print("baseline standcal --help (process start only): wall median %.2f ms (min %.2f), CPU median %.2f ms (min %.2f)"
      % (w, wmin, c, cmin))
PY
