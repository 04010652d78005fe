#!/usr/bin/env bash
# standd's CPU cost and frame loss while it acquires an SLCAN IMU from sim_stand (docs/performance.md).
#
#   bench/acquire_cpu.sh [BUILD_DIR] [SAMPLE_RATE_HZ] [SECONDS]
#
# Starts sim_stand (config/sim.toml, Modbus TCP on a free port, SLCAN on a pty) at the given
# IMU sample rate (4 CAN frames a sample: 1000 Hz = 4,000 frames/s, 2000 Hz = 8,000 frames/s)
# and an idle standd (table polled every 250 ms, heartbeat every 200 ms, the IMU decoded into
# the sample buffer), then reads /proc/PID/stat (utime + stime) over SECONDS and prints the
# share of one core, and the frames, samples, decode errors and lost samples (by the IMU's
# counter signal) that standd reports in GET /v1/stand over the same window.
set -euo pipefail
build=${1:-build}
rate=${2:-1000}
seconds=${3:-60}
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
cleanup() {
  [[ -n ${standd_pid:-} ]] && kill "$standd_pid" 2>/dev/null || true
  [[ -n ${sim_pid:-} ]] && kill "$sim_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  # sim_stand's own account on exit: "overrun" counts samples it dropped because its output
  # queue (64 KiB) was full — a reader that fell behind, or a sim that was itself starved.
  grep -h "sim_stand: stopped" "$tmp/sim.log" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

# Deliveries every 1 ms (a USB adapter's frame), not config/sim.toml's 4: the most wake-ups a
# real adapter gives standd, as the figures in docs/performance.md were measured.
sed -e "s|^imu_rate_hz = .*|imu_rate_hz = $rate|" \
    -e "s|^delivery_ms = .*|delivery_ms = 1.0|" \
    -e "s|^api = .*|api = \"unix:$tmp/api.sock\"|" \
    -e "s|^state_dir = .*|state_dir = \"$tmp/state\"|" \
    "$src/config/sim.toml" >"$tmp/sim.toml"
coproc SIM { exec "$build/sim_stand/sim_stand" --config "$tmp/sim.toml" --port 0 --no-links 2>"$tmp/sim.log"; }
sim_pid=$SIM_PID
read -r -t 10 ready <&"${SIM[0]}"
port=$(sed -E 's/.*"modbus":"tcp:[^:]+:([0-9]+)".*/\1/' <<<"$ready")
pty=$(sed -E 's/.*"imu":"slcan:([^"]+)".*/\1/' <<<"$ready")
sed -e "s|^port = 1502|port = $port|" -e "s|^device = \"/tmp/calstand-sim/imu-slcan\".*|device = \"$pty\"|" \
    "$tmp/sim.toml" >"$tmp/standd.toml"
"$build/daemon/standd" --config "$tmp/standd.toml" --log-level warn >"$tmp/standd.log" 2>&1 &
standd_pid=$!

api() { curl -s --unix-socket "$tmp/api.sock" "http://localhost$1"; }
for _ in $(seq 100); do
  [[ -S $tmp/api.sock ]] && api /v1/health | grep -q '"imu_streaming":true' && break
  sleep 0.1
done
sleep 2  # past start-up
ticks() { awk '{print $14 + $15}' "/proc/$standd_pid/stat"; }
imu() { api /v1/stand | /usr/bin/python3 -c 'import json,sys; i=json.load(sys.stdin)["imu"]; print(i["frames"], i["samples"], i["errors"], i["lost"])'; }
read -r f0 s0 e0 l0 < <(imu)
t0=$(ticks); w0=$(date +%s.%N)
sleep "$seconds"
t1=$(ticks); w1=$(date +%s.%N)
read -r f1 s1 e1 l1 < <(imu)
hz=$(getconf CLK_TCK)
/usr/bin/python3 - "$t0" "$t1" "$w0" "$w1" "$hz" "$rate" "$f0" "$f1" "$s0" "$s1" "$e0" "$e1" "$l0" "$l1" <<'PY'
import sys
t0, t1, w0, w1, hz, rate = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
f0, f1, s0, s1, e0, e1, l0, l1 = map(int, sys.argv[7:15])
wall = w1 - w0
cpu = (t1 - t0) / hz / wall * 100
expected = rate * wall
print(f"rate {rate:.0f} Hz ({4*rate:.0f} frames/s) over {wall:.1f} s: standd CPU {cpu:.2f} % of one core")
print(f"frames {f1-f0}, samples {s1-s0} (expected about {expected:.0f}), decode errors {e1-e0}, lost by counter {l1-l0}")
PY
