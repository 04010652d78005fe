#!/usr/bin/python3
"""Acceptance: standd against a stand that is NOT sim_stand, written here from SPEC only.

    foreign_stand.py --standd BUILD/daemon/standd --source SRC

The table is a pymodbus TCP server with the register map of config/sim.toml's [table]
(SPEC §5: int32 big-endian targets/encoders/rates, a command word move/rate/stop, a status word
with in_position/fault/interlock bits, a heartbeat register) and a kinematic model: moves at
60 °/s, spins at the commanded rate, stop holds. Its true angles are the commanded ones plus a
bias of about 1° per axis — a badly aligned stand — and the encoders read the true angles.
The IMU is a python-can slcan bus writing the [[imu.signal]] frames of the same config into a
pty pair made by socat, at 200 samples/s, from a truth model computed here with numpy:
y = (I + M) x + B + white noise, x = A·[0,0,g] (accelerometer) and A·Ω_enu + ω_table (gyro),
A = A_mount · A_inner(θ2) · A_outer(θ1) · A_base with A_i(θ) = R(axis_i, θ)ᵀ (SPEC §5).

standd runs plans/demo.toml (settle 0.5 s, dwell 1 s: about 90 s) to `done`; then
  - every parameter of both triads solved with encoder angles (result.json) is within 4σ of
    this stand's truth (e = P_jj − 1, p_jk = 2 P_jk with P the symmetric polar factor of I + M);
  - the commanded-angle solutions are visibly worse: the vector method with commanded angles
    misses its truth by more than 10σ somewhere, and by more than with encoder angles.
    A 1° stand-angle error tilts the reference by 0.017 rad, g·0.017 ≈ 0.17 m/s² against a
    per-step mean noise of about 4e-4 m/s²; even what the fit cannot absorb into a rotation is
    some 50σ on the accelerometer (measured: 40–60σ), so 10σ fails only if the commanded
    angles were not used. The noise is seeded (numpy, 424242) but the sample count per step
    follows the wall clock, so runs are not bit-identical; 4σ on 18 parameters fails by
    chance with probability about 1e-3.
"""

import argparse
import json
import logging
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import tomllib

import can
import numpy as np
from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartTcpServer

logging.getLogger("pymodbus").setLevel(logging.CRITICAL)  # no tracebacks when standd leaves

OMEGA = 7.2921150e-5
RNG = np.random.default_rng(424242)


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


class Stand:
    """Table kinematics and IMU truth, shared by the Modbus server and the IMU thread."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.axes = cfg["table"]["axis"]
        assert [a["name"] for a in self.axes] == ["outer", "inner"]
        for a in self.axes:  # the encodings implemented below
            for k in ("target", "encoder", "rate"):
                assert a[k]["type"] == "int32" and a[k]["word_order"] == "big", a[k]
        assert cfg["stand"]["base"] == cfg["stand"]["mount"] == {"alpha_deg": 0.0, "beta_deg": 0.0, "gamma_deg": 0.0}
        self.bias_deg = [1.0, -0.8]
        self.lock = threading.Lock()
        self.mode = ["hold", "hold"]
        self.angle0 = [self.bias_deg[0], self.bias_deg[1]]
        self.t0 = [time.monotonic()] * 2
        self.goal = list(self.angle0)
        self.rate = [0.0, 0.0]
        self.move_rate = 90.0
        lat = cfg["site"]["latitude_deg"]
        self.g = somigliana(lat, cfg["site"]["height_m"])
        self.omega_enu = np.array([0.0, OMEGA * math.cos(math.radians(lat)), OMEGA * math.sin(math.radians(lat))])
        self.Ma = np.array([[0.012, 0.0015, -0.0007], [-0.0004, -0.009, 0.0011], [0.0016, 0.0003, 0.015]])
        self.Ba = np.array([0.07, -0.05, 0.09])
        self.Mg = np.array([[-0.01, 0.0009, 0.0012], [0.0002, 0.013, -0.0006], [-0.0004, 0.0011, 0.017]])
        self.Bg = np.array([0.011, -0.014, 0.008])
        self.acc_sd, self.gyro_sd = 4e-3, 6e-4  # per sample at 200 Hz

    def state(self, i, t):
        """(true angle, rate, in_position) of axis i at time t."""
        dt = t - self.t0[i]
        if self.mode[i] == "move":
            d = self.goal[i] - self.angle0[i]
            need = abs(d) / self.move_rate
            if dt >= need:
                return self.goal[i], 0.0, True
            return self.angle0[i] + math.copysign(self.move_rate * dt, d), math.copysign(self.move_rate, d), False
        if self.mode[i] == "spin":
            return self.angle0[i] + self.rate[i] * dt, self.rate[i], dt > 0.2
        return self.angle0[i], 0.0, True

    def command(self, i, word, target_deg, rate_dps):
        cmd = self.axes[i]["command"]
        with self.lock:
            t = time.monotonic()
            angle, _, _ = self.state(i, t)
            self.angle0[i], self.t0[i] = angle, t
            if word == cmd["move"]:
                self.mode[i], self.goal[i] = "move", target_deg + self.bias_deg[i]
                # Turn the short way round, like a drive on a continuous axis.
                self.goal[i] = angle + ((self.goal[i] - angle + 180.0) % 360.0 - 180.0)
            elif word == cmd["rate"]:
                self.mode[i], self.rate[i] = "spin", rate_dps
            else:
                self.mode[i] = "hold"

    def attitude(self, angles):
        A = np.eye(3)
        for a, th in zip(self.axes, angles):
            A = rot(a["axis"], th).T @ A
        return A

    def imu(self, t):
        with self.lock:
            st = [self.state(i, t) for i in range(2)]
        angles = [s[0] for s in st]
        A = self.attitude(angles)
        # Table rate in body axes: outer's axis carried by the inner carriage, inner's as is.
        w = rot(self.axes[1]["axis"], angles[1]).T @ np.asarray(self.axes[0]["axis"]) * math.radians(st[0][1]) \
            + np.asarray(self.axes[1]["axis"]) * math.radians(st[1][1])
        f = A @ np.array([0, 0, self.g])
        acc = (np.eye(3) + self.Ma) @ f + self.Ba + RNG.normal(0, self.acc_sd, 3)
        gyro = (np.eye(3) + self.Mg) @ (A @ self.omega_enu + w) + self.Bg + RNG.normal(0, self.gyro_sd, 3)
        return acc, gyro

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


def serve_modbus(stand, port):
    hr_block, ir_block = None, None

    class Holding(ModbusSequentialDataBlock):
        def setValues(self, address, values):
            super().setValues(address, values)
            for i, a in enumerate(stand.axes):
                c = a["command"]["register"]
                if c in range(address, address + len(values)):
                    target = s32(super().getValues(a["target"]["register"], 2)) * a["target"]["scale"]
                    rate = s32(super().getValues(a["rate"]["register"], 2)) * a["rate"]["scale"]
                    stand.command(i, values[c - address], target, rate)

    class Inputs(ModbusSequentialDataBlock):
        def getValues(self, address, count=1):
            t = time.monotonic()
            with stand.lock:
                st = [stand.state(i, t) for i in range(2)]
            for i, a in enumerate(stand.axes):
                ang = (st[i][0] + 180.0) % 360.0 - 180.0
                super().setValues(a["encoder"]["register"], u16pair(round(ang / a["encoder"]["scale"])))
                s = a["status"]
                word = (int(st[i][2]) << s["in_position_bit"]) | (1 << s["interlock_ok_bit"])
                super().setValues(s["register"], [word])
            return super().getValues(address, count)

    hr_block = Holding(0, [0] * 200)
    ir_block = Inputs(0, [0] * 200)
    store = ModbusSlaveContext(hr=hr_block, ir=ir_block, zero_mode=True)
    unit = stand.cfg["table"]["unit_id"]
    StartTcpServer(context=ModbusServerContext(slaves={unit: store}, single=False),
                   address=("127.0.0.1", port))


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


def stream_imu(stand, cfg, device, stop, rate_hz=200.0):
    bus = can.Bus(interface="slcan", channel=device, bitrate=1000000, sleep_after_open=0)
    order = sorted({s["frame"] for s in cfg["imu"]["signal"]})
    assert order[-1] == cfg["imu"]["sample_frame"]  # the completing frame goes last
    k, t_next = 0, time.monotonic()
    try:
        while not stop.is_set():
            acc, gyro = stand.imu(t_next)
            frames = signal_frames(cfg, acc, gyro, k % 65536)
            for fid in order:
                bus.send(can.Message(arbitration_id=fid, is_extended_id=False, data=frames[fid]))
            k += 1
            t_next += 1.0 / rate_hz
            time.sleep(max(0.0, t_next - time.monotonic()))
    finally:
        bus.shutdown()


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def api(sock, method, path, body=None):
    cmd = ["curl", "-s", "-m", "10", "--unix-socket", sock, "-X", method, "-w", "\n%{http_code}",
           "http://localhost" + path]
    if body is not None:
        cmd += ["-H", "Content-Type: application/json", "--data-binary", json.dumps(body)]
    out = subprocess.run(cmd, capture_output=True, text=True).stdout
    text, _, code = out.rpartition("\n")
    return int(code or 0), (json.loads(text) if text.strip() else None)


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


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--source", required=True)
    args = p.parse_args()
    with open(os.path.join(args.source, "config", "sim.toml"), "rb") as f:
        cfg = tomllib.load(f)
    stand = Stand(cfg)
    tmp = tempfile.mkdtemp(prefix="standd-foreign-")
    port = free_port()
    threading.Thread(target=serve_modbus, args=(stand, port), daemon=True).start()
    a, b = os.path.join(tmp, "imu-a"), os.path.join(tmp, "imu-b")
    socat = subprocess.Popen(["socat", "pty,raw,echo=0,link=" + a, "pty,raw,echo=0,link=" + b],
                             stderr=subprocess.DEVNULL)
    for _ in range(50):
        if os.path.exists(a) and os.path.exists(b):
            break
        time.sleep(0.1)
    stop = threading.Event()
    threading.Thread(target=stream_imu, args=(stand, cfg, a, stop), daemon=True).start()

    with open(os.path.join(args.source, "config", "sim.toml"), encoding="utf-8") as f:
        text = f.read()
    text = text.replace('api = "unix:/run/standd/api.sock"', 'api = "unix:%s/api.sock"' % tmp)
    text = text.replace('state_dir = "/tmp/calstand-sim/state"', 'state_dir = "%s/state"' % tmp)
    text = text.replace('plans_dirs = ["/etc/standd/plans", "/usr/share/standd/plans"]', 'plans_dirs = ["%s"]' % tmp)
    text = text.replace("port = 1502", "port = %d" % port, 1)
    text = text.replace('device = "/tmp/calstand-sim/imu-slcan"', 'device = "%s"' % b, 1)
    with open(os.path.join(tmp, "standd.toml"), "w", encoding="utf-8") as f:
        f.write(text)
    with open(os.path.join(args.source, "plans", "demo.toml"), encoding="utf-8") as f:
        plan = f.read().replace('name = "demo"', 'name = "foreign"').replace("dwell_s = 3.0", "dwell_s = 1.0").replace("settle_s = 1.0", "settle_s = 0.5")
    assert "dwell_s = 1.0" in plan and "settle_s = 0.5" in plan, "plans/demo.toml changed"
    assert "port = %d" % port in text and 'device = "%s"' % b in text, "config/sim.toml changed"
    with open(os.path.join(tmp, "foreign.toml"), "w", encoding="utf-8") as f:
        f.write(plan)

    sock = os.path.join(tmp, "api.sock")
    log = open(os.path.join(tmp, "standd.log"), "wb")
    standd = subprocess.Popen([args.standd, "--config", os.path.join(tmp, "standd.toml")],
                              stdout=log, stderr=subprocess.STDOUT)
    try:
        for _ in range(150):
            if os.path.exists(sock):
                code, h = api(sock, "GET", "/v1/health")
                if code == 200 and h["table_connected"] and h["imu_streaming"]:
                    break
            time.sleep(0.2)
        else:
            raise AssertionError("standd not up")
        code, body = api(sock, "POST", "/v1/sessions", {"plan": "foreign", "dut": "FOREIGN-1"})
        assert code == 201, (code, body)
        sid = body["id"]
        deadline, last = time.monotonic() + 240, None
        while time.monotonic() < deadline:
            code, s = api(sock, "GET", "/v1/sessions/" + sid)
            if (s["state"], s["step"]) != last:
                print("  %s step %d/%d eta %.0f s" % (s["state"], s["step"], s["steps"], s["eta_s"]), flush=True)
                last = (s["state"], s["step"])
            if s["state"] in ("done", "failed", "aborted", "interrupted"):
                break
            time.sleep(0.5)
        assert s["state"] == "done", s
        code, result = api(sock, "GET", "/v1/sessions/%s/result" % sid)
        assert code == 200
        truth = stand.truth()
        for triad in ("accelerometer", "gyroscope"):
            z, where = worst_z(result[triad], truth[triad])
            print("  %s, nonlinear, encoder angles: worst %.2f σ (%s)" % (triad, z, where))
            assert z <= 4.0, (triad, where, z)
        variants = {(v["method"], v["angles"]): v for v in result["variants"]}
        for triad in ("accelerometer", "gyroscope"):
            z_enc, _ = worst_z(variants[("vector", "encoder")][triad], truth[triad])
            z_cmd, where = worst_z(variants[("vector", "commanded")][triad], truth[triad])
            zl_enc, _ = worst_z(variants[("linear", "encoder")][triad], truth[triad])
            zl_cmd, _ = worst_z(variants[("linear", "commanded")][triad], truth[triad])
            print("  %s, vector: encoder %.1f σ, commanded %.1f σ (%s); linear: encoder %.1f σ, commanded %.1f σ"
                  % (triad, z_enc, z_cmd, where, zl_enc, zl_cmd))
            assert z_cmd > 10.0 and z_cmd > z_enc, (triad, z_enc, z_cmd)
        print("ok foreign stand")
    finally:
        standd.send_signal(signal.SIGTERM)
        try:
            standd.wait(timeout=6)
        except subprocess.TimeoutExpired:
            standd.kill()
        stop.set()
        time.sleep(0.1)
        socat.kill()
        socat.wait()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
