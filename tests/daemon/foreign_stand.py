#!/usr/bin/python3
"""Acceptance: standd against a stand that is NOT sim_stand, written here from the contract only.

    foreign_stand.py --standd BUILD/daemon/standd --source SRC [CASE]

The table is a pymodbus TCP server with the register map of config/sim.toml's [table]
(int32 big-endian targets/encoders/rates, a command word move/rate/stop/reset, a status word
with in_position/fault/interlock/watchdog bits, a heartbeat register) and a drive model of its
own: moves at 180 °/s, spins that ramp at 120 °/s² and brake at it, faults that latch until the
reset code (stop does not clear them), limit switches a little past a limited axis's soft
limits, a communication watchdog that latches a fault on every axis when the heartbeat counter
has not changed for 1 s, single-turn encoders (and targets) where the config says modulo_deg.
Its true angles are the commanded ones plus a bias of about 1° per axis — a badly aligned
stand — and the encoders read the true angles. The IMU is a python-can slcan bus writing the
[[imu.signal]] frames of the same config into a pty pair made by socat, at 200 samples/s, from
a truth model computed here with numpy: y = (I + M) x + B + white noise, x = A·[0,0,g]
(accelerometer) and A·Ω_enu + ω_table (gyro), A = A_mount · A_inner(θ2) · A_outer(θ1) · A_base
with A_i(θ) = R(axis_i, θ)ᵀ. The stand can be power-cycled (the Modbus server and the IMU's pty
go away and come back) and can deliver a burst of old frames (an adapter's buffer).

Cases (one ctest each):
  demo          plans/demo.toml (1 s dwells) on config/sim.toml's stand (slip rings) to done;
                every parameter within 4σ of this stand's truth, the commanded-angle vector
                solution > 10σ off (the 1° angle error), worse than with encoder angles.
  envelope      the outer axis limited to ±720°, spins of +1, −1, +2, −2 revolutions from 300°:
                done with the table never beyond ±720°; a static target no equivalent brings
                inside the inner axis's ±120° and a spin longer than the travel are refused by
                plan-check (exit 3) and the API (422), naming the axis.
  kill9_reset   kill -9 during a spin: the drives latch (watchdog); after the restart health is
                503 "degraded", resume 409 naming the fault, POST /v1/stand/reset 200, resume
                to done with the accelerometer within 4σ.
  power_cycle   the stand loses power while standd runs: table and IMU come back by
                themselves (health 200 again) and the next session is done.
  one_daemon    a second standd, and standd --probe, on the same stand are refused naming the
                holder; the running session is untouched (done).
  backlog_probe 3 s of old frames arrive in a burst right after the probe opens the line: the
                probe reports the true 200 Hz within 5 %.
"""

import argparse
import json
import logging
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import threading
import time
import tomllib
import asyncio

import can
import numpy as np
from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server.async_io import ModbusTcpServer

logging.getLogger("pymodbus").setLevel(logging.CRITICAL)  # no tracebacks when standd leaves
logging.getLogger("asyncio").setLevel(logging.CRITICAL)

OMEGA = 7.2921150e-5
RNG = np.random.default_rng(424242)
ARGS = None
TMP = None
IMU_RATE_HZ = 200.0
CHILDREN = []  # every process started, killed at the end whatever happened


def rot(axis, deg):
    """Active right-hand rotation by deg about the unit vector axis (Rodrigues)."""
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    t = math.radians(deg)
    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def somigliana(lat_deg, h_m):
    s2 = math.sin(math.radians(lat_deg)) ** 2
    g0 = 9.7803253359 * (1 + 0.00193185265241 * s2) / math.sqrt(1 - 0.00669437999013 * s2)
    # Second-order free-air correction (WGS-84).
    a, f, m = 6378137.0, 1 / 298.257223563, 0.00344978650684
    return g0 * (1 - 2 / a * (1 + f + m - 2 * f * s2) * h_m + 3 / a ** 2 * h_m ** 2)


class Drive:
    """One axis's drive, stepped in small time increments under the stand's lock."""

    MOVE_DPS = 180.0
    ACCEL = 120.0
    QUICK_STOP = 480.0
    LIMIT_SWITCH = 0.2  # past a soft limit

    def __init__(self, cfg_axis, bias_deg):
        self.cfg = cfg_axis
        self.bias = bias_deg
        self.limited = not cfg_axis.get("continuous", False)
        self.lo, self.hi = cfg_axis.get("min_deg", -180.0), cfg_axis.get("max_deg", 180.0)
        self.modulo = cfg_axis["encoder"].get("modulo_deg")
        self.angle = bias_deg  # powered up holding commanded 0
        self.vel = 0.0
        self.mode = "hold"  # hold, move, spin, brake
        self.goal = self.angle
        self.rate = 0.0
        self.fault = False
        self.watchdog = False
        self.extremes = [self.angle, self.angle]

    def target_of(self, register_deg):
        """The angle a target register means: absolute, or one turn for a single-turn drive."""
        if self.modulo:
            near = self.angle if not self.limited else 0.5 * (self.lo + self.hi)
            return register_deg + self.modulo * round((near - register_deg) / self.modulo)
        if not self.limited:  # slip rings: the short way round
            return register_deg + 360.0 * round((self.angle - register_deg) / 360.0)
        return register_deg

    def command(self, word, target_deg, rate_dps):
        c = self.cfg["command"]
        if word == c.get("reset"):
            self.fault = self.watchdog = False
        elif word == c["stop"]:
            if self.mode != "hold":
                self.mode = "brake"
        elif self.fault:
            return  # a faulted drive ignores motion
        elif word == c["move"]:
            goal = self.target_of(target_deg)
            if self.limited and not (self.lo - 1e-6 <= goal <= self.hi + 1e-6):
                self.trip(False)  # refused: beyond the travel
                return
            self.mode, self.goal, self.vel = "move", goal + self.bias, 0.0
        elif word == c["rate"]:
            self.mode, self.rate = "spin", rate_dps

    def trip(self, watchdog):
        self.fault = True
        self.watchdog = self.watchdog or watchdog
        if self.mode != "hold":
            self.mode = "brake"

    def step(self, dt):
        if self.mode == "move":
            d = self.goal - self.angle
            if abs(d) <= self.MOVE_DPS * dt:
                self.angle, self.mode, self.vel = self.goal, "hold", 0.0
            else:
                self.vel = math.copysign(self.MOVE_DPS, d)
                self.angle += self.vel * dt
        elif self.mode in ("spin", "brake"):
            want = self.rate if self.mode == "spin" else 0.0
            a = (self.QUICK_STOP if self.fault else self.ACCEL) * dt
            v0 = self.vel
            self.vel = min(want, v0 + a) if want > v0 else max(want, v0 - a)
            self.angle += 0.5 * (v0 + self.vel) * dt
            if self.mode == "brake" and self.vel == 0.0:
                self.mode = "hold"
        self.extremes = [min(self.extremes[0], self.angle), max(self.extremes[1], self.angle)]
        if self.limited and not self.fault and not (self.lo - self.LIMIT_SWITCH <= self.angle <= self.hi + self.LIMIT_SWITCH):
            self.trip(False)

    def in_position(self):
        if self.fault:
            return False
        if self.mode == "hold":
            return True
        return self.mode == "spin" and abs(self.vel - self.rate) < 1e-9

    def encoder(self):
        return self.angle % self.modulo if self.modulo else self.angle

    def power_cycle(self):
        self.mode, self.vel, self.fault, self.watchdog = "hold", 0.0, False, False


class Stand:
    """Table and IMU truth, shared by the Modbus server, the IMU thread and the clock thread."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.axes = cfg["table"]["axis"]
        assert [a["name"] for a in self.axes] == ["outer", "inner"]
        for a in self.axes:  # the encodings implemented below
            for k in ("target", "encoder", "rate"):
                assert a[k]["type"] == "int32" and a[k]["word_order"] == "big", a[k]
        assert cfg["stand"]["base"] == cfg["stand"]["mount"] == {"alpha_deg": 0.0, "beta_deg": 0.0, "gamma_deg": 0.0}
        self.lock = threading.Lock()
        self.drives = [Drive(self.axes[0], 1.0), Drive(self.axes[1], -0.8)]
        hb = cfg["table"].get("heartbeat")
        self.hb_register = hb["register"] if hb else None
        self.watchdog_s = hb.get("watchdog_ms", 5 * hb["period_ms"]) / 1000.0 if hb else None
        self.hb_value, self.hb_changed, self.hb_armed = None, 0.0, False
        self.powered = True
        self.t = time.monotonic()
        lat = cfg["site"]["latitude_deg"]
        self.g = somigliana(lat, cfg["site"]["height_m"])
        self.omega_enu = np.array([0.0, OMEGA * math.cos(math.radians(lat)), OMEGA * math.sin(math.radians(lat))])
        self.Ma = np.array([[0.012, 0.0015, -0.0007], [-0.0004, -0.009, 0.0011], [0.0016, 0.0003, 0.015]])
        self.Ba = np.array([0.07, -0.05, 0.09])
        self.Mg = np.array([[-0.01, 0.0009, 0.0012], [0.0002, 0.013, -0.0006], [-0.0004, 0.0011, 0.017]])
        self.Bg = np.array([0.011, -0.014, 0.008])
        self.acc_sd, self.gyro_sd = 4e-3, 6e-4  # per sample at 200 Hz

    def advance(self):
        """Steps the drives to now (in ≤ 1 ms steps) and runs the watchdog. Caller holds lock."""
        now = time.monotonic()
        while self.t < now:
            dt = min(1e-3, now - self.t)
            for d in self.drives:
                d.step(dt)
            self.t += dt
        if self.watchdog_s and self.hb_armed and now - self.hb_changed > self.watchdog_s:
            for d in self.drives:
                d.trip(True)

    def heartbeat(self, value):
        with self.lock:
            self.advance()
            if self.hb_value is not None and value != self.hb_value:
                self.hb_armed, self.hb_changed = True, time.monotonic()
            self.hb_value = value

    def command(self, i, word, target_deg, rate_dps):
        with self.lock:
            self.advance()
            self.drives[i].command(word, target_deg, rate_dps)

    def power_cycle(self):
        with self.lock:
            self.advance()
            for d in self.drives:
                d.power_cycle()
            self.hb_value, self.hb_armed = None, False

    def attitude(self, angles):
        A = np.eye(3)
        for a, th in zip(self.axes, angles):
            A = rot(a["axis"], th).T @ A
        return A

    def imu(self):
        with self.lock:
            self.advance()
            angles = [d.angle for d in self.drives]
            rates = [d.vel for d in self.drives]
        A = self.attitude(angles)
        # Table rate in body axes: outer's axis carried by the inner carriage, inner's as is.
        w = rot(self.axes[1]["axis"], angles[1]).T @ np.asarray(self.axes[0]["axis"]) * math.radians(rates[0]) \
            + np.asarray(self.axes[1]["axis"]) * math.radians(rates[1])
        f = A @ np.array([0, 0, self.g])
        acc = (np.eye(3) + self.Ma) @ f + self.Ba + RNG.normal(0, self.acc_sd, 3)
        gyro = (np.eye(3) + self.Mg) @ (A @ self.omega_enu + w) + self.Bg + RNG.normal(0, self.gyro_sd, 3)
        return acc, gyro

    def extremes(self):
        with self.lock:
            return [list(d.extremes) for d in self.drives]

    def truth(self):
        out = {}
        for name, M, B in (("accelerometer", self.Ma, self.Ba), ("gyroscope", self.Mg, self.Bg)):
            F = np.eye(3) + M
            w, V = np.linalg.eigh(F @ F.T)
            P = V @ np.diag(np.sqrt(w)) @ V.T  # symmetric polar factor
            out[name] = {"bias": list(B), "scale_error": [P[j, j] - 1 for j in range(3)],
                         "nonorthogonality": {"xy": 2 * P[0, 1], "xz": 2 * P[0, 2], "yz": 2 * P[1, 2]},
                         "M": M}
        return out


def s32(words):
    v = (words[0] << 16) | words[1]
    return v - (1 << 32) if v & 0x80000000 else v


def u16pair(v):
    v &= 0xFFFFFFFF
    return [v >> 16, v & 0xFFFF]


class ModbusSide:
    """The drives' Modbus TCP server on its own asyncio loop; stop() and start() power-cycle it."""

    def __init__(self, stand, port):
        self.stand, self.port = stand, port
        self.loop = asyncio.new_event_loop()
        threading.Thread(target=self.loop.run_forever, daemon=True).start()
        self.server = None
        stand_ref = stand

        class Holding(ModbusSequentialDataBlock):
            def setValues(self, address, values):
                super().setValues(address, values)
                if stand_ref.hb_register is not None and stand_ref.hb_register in range(address, address + len(values)):
                    stand_ref.heartbeat(values[stand_ref.hb_register - address])
                for i, a in enumerate(stand_ref.axes):
                    c = a["command"]["register"]
                    if c in range(address, address + len(values)):
                        target = s32(super().getValues(a["target"]["register"], 2)) * a["target"]["scale"]
                        rate = s32(super().getValues(a["rate"]["register"], 2)) * a["rate"]["scale"]
                        stand_ref.command(i, values[c - address], target, rate)

        class Inputs(ModbusSequentialDataBlock):
            def getValues(self, address, count=1):
                with stand_ref.lock:
                    stand_ref.advance()
                    for a, d in zip(stand_ref.axes, stand_ref.drives):
                        super().setValues(a["encoder"]["register"], u16pair(round(d.encoder() / a["encoder"]["scale"])))
                        s = a["status"]
                        word = (int(d.in_position()) << s["in_position_bit"]) | (int(d.fault) << s["fault_bit"]) \
                            | (1 << s["interlock_ok_bit"])
                        if "watchdog_bit" in s:
                            word |= int(d.watchdog) << s["watchdog_bit"]
                        super().setValues(s["register"], [word])
                return super().getValues(address, count)

        store = ModbusSlaveContext(hr=Holding(0, [0] * 200), ir=Inputs(0, [0] * 200), zero_mode=True)
        self.context = ModbusServerContext(slaves={stand.cfg["table"]["unit_id"]: store}, single=False)
        self.start()

    def _run(self, coro):
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(timeout=10)

    def start(self):
        async def up():
            self.server = ModbusTcpServer(self.context, address=("127.0.0.1", self.port),
                                          allow_reuse_address=True, loop=self.loop)
            asyncio.ensure_future(self.server.serve_forever())
            await asyncio.wait_for(self.server.serving, 5)
        self._run(up())

    def stop(self):
        async def down():
            await self.server.shutdown()
        self._run(down())


def signal_frames(cfg, acc, gyro, counter):
    """The [[imu.signal]] map (Intel, whole bytes here) into frames id → 8 bytes."""
    values = {"acc_x": acc[0], "acc_y": acc[1], "acc_z": acc[2], "gyro_x": gyro[0],
              "gyro_y": gyro[1], "gyro_z": gyro[2], "counter": counter, "temperature": 24.0}
    frames = {}
    for s in cfg["imu"]["signal"]:
        assert s["byte_order"] == "little" and s["start_bit"] % 8 == 0 and s["length"] % 8 == 0, s
        raw = round((values[s["quantity"]] - s.get("offset", 0.0)) / s["scale"])
        raw &= (1 << s["length"]) - 1
        data = frames.setdefault(s["frame"], bytearray(8))
        data[s["start_bit"] // 8:(s["start_bit"] + s["length"]) // 8] = raw.to_bytes(s["length"] // 8, "little")
    return frames


class ImuSide:
    """socat's pty pair and a python-can slcan writer at 200 Hz; power_off() removes the pty."""

    def __init__(self, stand, cfg):
        self.stand, self.cfg = stand, cfg
        self.a, self.b = os.path.join(TMP, "imu-a"), os.path.join(TMP, "imu-b")
        self.burst_s = 0.0
        self.k = 0
        self.start()

    def start(self):
        for link in (self.a, self.b):  # a socat that did not get to clean up
            if os.path.islink(link):
                os.unlink(link)
        self.socat = subprocess.Popen(["socat", "pty,raw,echo=0,link=" + self.a, "pty,raw,echo=0,link=" + self.b],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        CHILDREN.append(self.socat)
        for _ in range(100):
            if os.path.exists(self.a) and os.path.exists(self.b):
                break
            time.sleep(0.05)
        self.stop_flag = threading.Event()
        self.thread = threading.Thread(target=self.stream, daemon=True)
        self.thread.start()

    def power_off(self):
        self.stop_flag.set()
        self.thread.join(timeout=5)
        self.socat.terminate()  # socat removes its links: the device path is gone
        self.socat.wait()

    def backlog(self, seconds):
        """Old frames an adapter kept: delivered as fast as the line takes them, now."""
        self.burst_s = seconds

    def send(self, bus, k):
        acc, gyro = self.stand.imu()
        frames = signal_frames(self.cfg, acc, gyro, k % 65536)
        for fid in sorted(frames):  # the completing frame (the highest id here) goes last
            bus.send(can.Message(arbitration_id=fid, is_extended_id=False, data=frames[fid]))

    def stream(self):
        assert max(s["frame"] for s in self.cfg["imu"]["signal"]) == self.cfg["imu"]["sample_frame"]
        bus = can.Bus(interface="slcan", channel=self.a, bitrate=1000000, sleep_after_open=0)
        t_next = time.monotonic()
        try:
            while not self.stop_flag.is_set():
                if self.burst_s:
                    n, self.burst_s = int(self.burst_s * IMU_RATE_HZ), 0.0
                    for _ in range(n):
                        self.send(bus, self.k)
                        self.k += 1
                    t_next = time.monotonic()
                self.send(bus, self.k)
                self.k += 1
                t_next += 1.0 / IMU_RATE_HZ
                time.sleep(max(0.0, t_next - time.monotonic()))
        except Exception:  # the pty went away under us (power off)
            pass
        finally:
            try:
                bus.shutdown()
            except Exception:
                pass


class ForeignStand:
    def __init__(self, config_text):
        self.text = config_text
        self.cfg = tomllib.loads(config_text)
        self.stand = Stand(self.cfg)
        self.port = free_port()
        self.modbus = ModbusSide(self.stand, self.port)
        self.imu = ImuSide(self.stand, self.cfg)

    def standd_config(self, name="standd.toml"):
        text = self.text
        text = text.replace('api = "unix:/run/standd/api.sock"', 'api = "unix:%s/api.sock"' % TMP)
        text = text.replace('state_dir = "/tmp/calstand-sim/state"', 'state_dir = "%s/state"' % TMP)
        text = text.replace('plans_dirs = ["/etc/standd/plans", "/usr/share/standd/plans"]', 'plans_dirs = ["%s"]' % TMP)
        text = text.replace("port = 1502", "port = %d" % self.port, 1)
        text = text.replace('device = "/tmp/calstand-sim/imu-slcan"', 'device = "%s"' % self.imu.b, 1)
        assert "port = %d" % self.port in text and 'device = "%s"' % self.imu.b in text, "config/sim.toml changed"
        path = os.path.join(TMP, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return path

    def power_cycle(self, off_s=2.0):
        self.modbus.stop()
        self.imu.power_off()
        self.stand.power_cycle()
        time.sleep(off_s)
        self.modbus.start()
        self.imu.start()

    def close(self):
        self.imu.power_off()


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


class Standd:
    def __init__(self, config, wait_ready=True):
        self.sock = os.path.join(TMP, "api.sock")
        self.log_path = os.path.join(TMP, "standd.log")
        self.proc = subprocess.Popen([ARGS.standd, "--config", config], stdout=open(self.log_path, "ab"),
                                     stderr=subprocess.STDOUT)
        CHILDREN.append(self.proc)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, "standd exited: " + self.log()
            if os.path.exists(self.sock):
                code, h = self.api("GET", "/v1/health")
                if code in (200, 503) and (not wait_ready or code == 200):
                    return
            time.sleep(0.2)
        raise AssertionError("standd not up: " + self.log())

    def log(self):
        with open(self.log_path, "rb") as f:
            return f.read().decode(errors="replace")[-3000:]

    def api(self, method, path, body=None):
        cmd = ["curl", "-s", "-m", "20", "--unix-socket", self.sock, "-X", method, "-w", "\n%{http_code}",
               "http://localhost" + path]
        if body is not None:
            cmd += ["-H", "Content-Type: application/json", "--data-binary", json.dumps(body)]
        out = subprocess.run(cmd, capture_output=True, text=True).stdout
        text, _, code = out.rpartition("\n")
        try:
            return int(code or 0), (json.loads(text) if text.strip() else None)
        except json.JSONDecodeError:
            return int(code or 0), text

    def wait(self, sid, pred, timeout_s, what):
        deadline, last, s = time.monotonic() + timeout_s, None, None
        while time.monotonic() < deadline:
            _, s = self.api("GET", "/v1/sessions/" + sid)
            if (s["state"], s["step"]) != last:
                print("  %s step %d/%d eta %.0f s %s" % (s["state"], s["step"], s["steps"], s["eta_s"], s["error"]),
                      flush=True)
                last = (s["state"], s["step"])
            if pred(s):
                return s
            if s["state"] in ("done", "failed", "aborted", "interrupted"):
                break  # it will not come now
            time.sleep(0.25)
        raise AssertionError("no %s: %s\n%s" % (what, s, self.log()))

    def wait_end(self, sid, timeout_s=240):
        return self.wait(sid, lambda s: s["state"] in ("done", "failed", "aborted", "interrupted"), timeout_s, "the end")

    def wait_health(self, code_wanted, timeout_s, until=lambda h: True):
        # A restarted daemon answers 503 "link down" before it has read the drives, so a
        # caller that needs the faults waits for them rather than for any 503.
        deadline, h = time.monotonic() + timeout_s, None
        while time.monotonic() < deadline:
            code, h = self.api("GET", "/v1/health")
            if code == code_wanted and until(h):
                return h
            time.sleep(0.2)
        raise AssertionError("health never %d: %s\n%s" % (code_wanted, h, self.log()))

    def terminate(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=6)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def worst_z(triad_result, truth):
    worst, where = 0.0, None
    for g, keys in (("bias", range(3)), ("scale_error", range(3)), ("nonorthogonality", ("xy", "xz", "yz"))):
        for k in keys:
            e, s, t = triad_result[g][k], triad_result["sigma"][g][k], truth[g][k]
            assert e is not None and s is not None and s > 0, (g, k, triad_result)
            z = abs(e - t) / s
            if z > worst:
                worst, where = z, "%s.%s" % (g, k)
    return worst, where


def write_plan(name, lines):
    with open(os.path.join(TMP, name + ".toml"), "w", encoding="utf-8") as f:
        f.write("\n".join(['name = "%s"' % name] + lines) + "\n")
    return os.path.join(TMP, name + ".toml")


# ---------------------------------------------------------------- the stands

def reference_text():
    with open(os.path.join(ARGS.source, "config", "sim.toml"), encoding="utf-8") as f:
        return f.read()


def envelope_text():
    """config/sim.toml with a cable wrap on the outer axis (±720°) and a tilt-limited inner
    axis (±120°) that keeps its single-turn encoder."""
    text = reference_text()
    outer = ("continuous = true\nmax_rate_dps = 200.0       # rate steps above this are refused by plan validation\n"
             "max_accel_dps2 = 120.0     # the drive's acceleration: spin-up and braking distances")
    inner = "continuous = true\nmax_rate_dps = 200.0\nmax_accel_dps2 = 120.0"
    assert outer in text and inner in text, "config/sim.toml changed"
    # The config's acceleration is below the drive's 120 °/s²: travel is planned with margin.
    text = text.replace(outer, "min_deg = -720.0\nmax_deg = 720.0\nmax_rate_dps = 200.0\nmax_accel_dps2 = 90.0", 1)
    text = text.replace(inner, "min_deg = -120.0\nmax_deg = 120.0\nmax_rate_dps = 200.0\nmax_accel_dps2 = 90.0", 1)
    return text


STATICS = [(o, i) for o in (0.0, 90.0, 180.0, -90.0) for i in (30.0, 110.0, -90.0)]


def statics(dwell_s=0.3, settle_s=0.2):
    lines = ["settle_s = %g" % settle_s, "dwell_s = %g" % dwell_s, 'calibrate = ["accelerometer"]']
    for o, i in STATICS:
        lines += ["[[step]]", "angles_deg = {outer = %g, inner = %g}" % (o, i)]
    return lines


def spins(rate=120.0):
    """The issue's plan: +1, −1, +2, −2 revolutions of the outer axis from 300°."""
    lines = ["[[step]]", "angles_deg = {outer = 300.0, inner = 0.0}"]
    for sign, revs in ((1, 1), (-1, 1), (1, 2), (-1, 2)):
        lines += ["[[step]]", "angles_deg = {inner = 0.0}", "rate_dps = {outer = %g}" % (sign * rate),
                  "revolutions = %d" % revs]
    return lines


# ---------------------------------------------------------------- cases

def case_demo():
    fs = ForeignStand(reference_text())
    with open(os.path.join(ARGS.source, "plans", "demo.toml"), encoding="utf-8") as f:
        plan = f.read().replace('name = "demo"', 'name = "foreign"')
    plan, n_dwell = re.subn(r"^dwell_s = [0-9.]+$", "dwell_s = 1.0", plan, flags=re.M)
    plan, n_settle = re.subn(r"^settle_s = [0-9.]+$", "settle_s = 0.5", plan, flags=re.M)
    assert n_dwell == 1 and n_settle == 1, "plans/demo.toml: no dwell_s or settle_s line"
    with open(os.path.join(TMP, "foreign.toml"), "w", encoding="utf-8") as f:
        f.write(plan)
    st = Standd(fs.standd_config())
    try:
        code, body = st.api("POST", "/v1/sessions", {"plan": "foreign", "dut": "FOREIGN-1"})
        assert code == 201, (code, body)
        s = st.wait_end(body["id"])
        assert s["state"] == "done", s
        code, result = st.api("GET", "/v1/sessions/%s/result" % body["id"])
        assert code == 200
        truth = fs.stand.truth()
        for triad in ("accelerometer", "gyroscope"):
            z, where = worst_z(result[triad], truth[triad])
            print("  %s, nonlinear, encoder angles: worst %.2f σ (%s)" % (triad, z, where))
            assert z <= 4.0, (triad, where, z)
        variants = {(v["method"], v["angles"]): v for v in result["variants"]}
        for triad in ("accelerometer", "gyroscope"):
            z_enc, _ = worst_z(variants[("vector", "encoder")][triad], truth[triad])
            z_cmd, where = worst_z(variants[("vector", "commanded")][triad], truth[triad])
            print("  %s, vector: encoder %.1f σ, commanded %.1f σ (%s)" % (triad, z_enc, z_cmd, where))
            assert z_cmd > 10.0 and z_cmd > z_enc, (triad, z_enc, z_cmd)
    finally:
        st.terminate()
        fs.close()


def case_envelope():
    fs = ForeignStand(envelope_text())
    config = fs.standd_config()
    plan = write_plan("envelope", statics() + spins())
    # The refusals, by plan-check and by the API: a static target of 200° on the ±120° inner
    # axis (its equivalents −160°, 560° are outside too), five revolutions on ±720°.
    tilt = write_plan("tilt", ['calibrate = ["accelerometer"]', "[[step]]", "angles_deg = {outer = 0.0, inner = 200.0}"])
    long = write_plan("long", ['calibrate = ["accelerometer"]'] + statics()[3:] +
                      ["[[step]]", "angles_deg = {inner = 0.0}", "rate_dps = {outer = 90.0}", "revolutions = 5"])
    for path, key in ((tilt, "step[1].angles_deg.inner"), (long, "step[13].rate_dps.outer")):
        r = subprocess.run([ARGS.standcal, "plan-check", path, "--config", config], capture_output=True, text=True)
        print("  plan-check %s: exit %d: %s" % (os.path.basename(path), r.returncode, r.stderr.strip()))
        assert r.returncode == 3 and key in r.stderr and "axis " + key.rsplit(".", 1)[1] in r.stderr, r
    r = subprocess.run([ARGS.standcal, "plan-check", plan, "--config", config, "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r
    travel = json.loads(r.stdout)["travel"]
    assert travel["ok"] and len(travel["steps"]) == 17, travel
    st = Standd(config)
    try:
        for name, axis in (("tilt", "inner"), ("long", "outer")):
            code, body = st.api("POST", "/v1/sessions", {"plan": name})
            print("  POST %s: %d %s" % (name, code, body["error"]))
            assert code == 422 and "axis " + axis in body["error"], (code, body)
        code, body = st.api("POST", "/v1/sessions", {"plan": "envelope"})
        assert code == 201, (code, body)
        s = st.wait_end(body["id"], 120)
        assert s["state"] == "done", s
        ext = fs.stand.extremes()
        print("  outer travelled %.1f..%.1f°, inner %.1f..%.1f°" % (ext[0][0], ext[0][1], ext[1][0], ext[1][1]))
        assert -720.0 <= ext[0][0] and ext[0][1] <= 720.0, ext
        assert -120.0 <= ext[1][0] and ext[1][1] <= 120.0, ext
        assert ext[0][1] - ext[0][0] > 1000.0, ext  # the +2 turns alone: it did spin
    finally:
        st.terminate()
        fs.close()


def case_kill9_reset():
    fs = ForeignStand(envelope_text())
    config = fs.standd_config()
    write_plan("envelope", statics() + spins())
    st = Standd(config)
    try:
        code, body = st.api("POST", "/v1/sessions", {"plan": "envelope"})
        assert code == 201, (code, body)
        sid = body["id"]
        st.wait(sid, lambda s: s["step"] >= 14 and s["state"] == "acquiring", 120, "a spin")
    except BaseException:
        st.terminate()
        fs.close()
        raise
    st.proc.kill()  # kill -9 during the spin
    st.proc.wait()
    time.sleep(1.5)  # longer than the drives' 1 s watchdog
    st = Standd(config, wait_ready=False)
    try:
        h = st.wait_health(503, 10, lambda h: h.get("table_connected") and h.get("faults"))
        print("  health after the restart: %s" % h["problems"])
        assert h["status"] == "degraded" and {f["axis"] for f in h["faults"]} == {"outer", "inner"}, h
        assert all(f["watchdog"] for f in h["faults"]), h
        _, s = st.api("GET", "/v1/sessions/" + sid)
        assert s["state"] == "interrupted", s
        code, body = st.api("POST", "/v1/sessions/%s/resume" % sid)
        print("  resume: %d %s" % (code, body["error"]))
        assert code == 409 and "holds a latched fault" in body["error"] and "watchdog" in body["error"], (code, body)
        code, body = st.api("POST", "/v1/stand/reset")
        print("  reset: %d %s" % (code, body))
        assert code == 200 and sorted(body["cleared"]) == ["inner", "outer"], (code, body)
        with open(st.log_path, encoding="utf-8", errors="replace") as f:
            assert re.search(r"audit: stand reset by unix:pid=\d+,uid=\d+: cleared outer, inner", f.read())
        st.wait_health(200, 10)
        code, body = st.api("POST", "/v1/sessions/%s/resume" % sid)
        assert code == 202, (code, body)
        s = st.wait_end(sid, 120)
        assert s["state"] == "done", s
        code, result = st.api("GET", "/v1/sessions/%s/result" % sid)
        z, where = worst_z(result["accelerometer"], fs.stand.truth()["accelerometer"])
        print("  after kill -9, reset and resume: accelerometer worst %.2f σ (%s)" % (z, where))
        assert z <= 4.0, (where, z)
    finally:
        st.terminate()
        fs.close()


def case_power_cycle():
    fs = ForeignStand(envelope_text())
    config = fs.standd_config()
    write_plan("quick", statics())
    st = Standd(config)
    try:
        fs.modbus.stop()
        fs.imu.power_off()
        fs.stand.power_cycle()
        h = st.wait_health(503, 10)
        _, stand = st.api("GET", "/v1/stand")
        print("  stand off: health %s; imu link %s" % (h["problems"], stand["imu"].get("link")))
        time.sleep(2.0)
        fs.modbus.start()
        fs.imu.start()
        t0 = time.monotonic()
        st.wait_health(200, 20)
        _, stand = st.api("GET", "/v1/stand")
        print("  back by itself after %.1f s; imu link %s" % (time.monotonic() - t0, stand["imu"].get("link")))
        assert stand["imu"]["link"]["reopens"] >= 1, stand
        code, body = st.api("POST", "/v1/sessions", {"plan": "quick"})
        assert code == 201, (code, body)
        s = st.wait_end(body["id"], 90)
        assert s["state"] == "done", s
    finally:
        st.terminate()
        fs.close()


def case_one_daemon():
    fs = ForeignStand(envelope_text())
    config = fs.standd_config()
    write_plan("quick", statics(dwell_s=0.5))
    st = Standd(config)
    try:
        code, body = st.api("POST", "/v1/sessions", {"plan": "quick"})
        assert code == 201, (code, body)
        sid = body["id"]
        st.wait(sid, lambda s: s["step"] >= 1, 60, "a step")
        other = subprocess.run([ARGS.standd, "--config", config], capture_output=True, text=True, timeout=10)
        print("  second standd: exit %d: %s" % (other.returncode, other.stderr.strip()))
        assert other.returncode != 0 and "held by standd pid %d" % st.proc.pid in other.stderr, other
        probe = subprocess.run([ARGS.standd, "--config", config, "--probe"], capture_output=True, text=True, timeout=20)
        print("  standd --probe: exit %d: %s" % (probe.returncode, probe.stderr.strip()))
        assert probe.returncode == 1 and "held by standd pid %d" % st.proc.pid in probe.stderr, probe
        s = st.wait_end(sid, 90)
        assert s["state"] == "done", s
    finally:
        st.terminate()
        fs.close()


def case_backlog_probe():
    fs = ForeignStand(reference_text())
    config = fs.standd_config()
    time.sleep(3.0)  # 3 s of stream that nobody read
    probe = subprocess.Popen([ARGS.standd, "--config", config, "--probe"], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)  # the probe has opened and flushed the line; the adapter's buffer follows
    fs.imu.backlog(3.0)
    out, err = probe.communicate(timeout=30)
    fs.close()
    assert probe.returncode == 0, err
    imu = json.loads(out)["imu"]
    rate, listened = imu["rate_hz"], imu["listen_s"]
    print("  probe after a 3 s backlog burst: %.1f Hz (true %.0f Hz); %d samples in %.0f s, a plain "
          "count says %.0f Hz" % (rate, IMU_RATE_HZ, imu["samples"], listened, imu["samples"] / listened))
    assert listened >= 3.0, imu  # the default window
    assert imu["samples"] > (listened + 2.0) * IMU_RATE_HZ, imu  # the burst did arrive
    assert abs(rate - IMU_RATE_HZ) <= 0.05 * IMU_RATE_HZ, rate


def main():
    global ARGS, TMP
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--standcal", default="")
    p.add_argument("--source", required=True)
    p.add_argument("case", nargs="?", default="demo")
    ARGS = p.parse_args()
    TMP = tempfile.mkdtemp(prefix="standd-foreign-")
    try:
        globals()["case_" + ARGS.case]()
        print("ok foreign stand", ARGS.case)
    finally:
        for child in CHILDREN:
            if child.poll() is None:
                child.kill()
                child.wait()
        if not os.environ.get("E2E_KEEP"):
            shutil.rmtree(TMP, ignore_errors=True)
        else:
            print("kept", TMP)


if __name__ == "__main__":
    main()
