#!/usr/bin/python3
"""Process-level acceptance tests of sim_stand: the real binary, real ptys and sockets, and
independent clients (mbpoll, python-can, a raw Modbus TCP socket, a raw pty reader).

    sim_acceptance.py --sim BUILD/sim_stand/sim_stand --source SRC CASE

Every case derives its config from config/sim.toml (changing only the keys it names), starts
sim_stand with --port 0 --no-links, reads the ready line, talks to it, and stops it with
SIGTERM (which must end it with status 0). Register addresses, types and the CAN signal map
are read from the config here with tomllib, independently of the C++ parser; the expected
IMU values are computed here from --print-truth with numpy, independently of the C++ model.
Exit status 0 = pass; a failed check raises and prints why.
"""

import argparse
import json
import os
import re
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import termios
import time
import tty

import numpy as np
import tomllib

ARGS = None
TMP = None


# ---------------------------------------------------------------- the simulator process

def make_config(overrides=None, text_edits=None):
    """config/sim.toml with `key = value` lines replaced (keys unique in the file)."""
    with open(os.path.join(ARGS.source, "config", "sim.toml"), encoding="utf-8") as f:
        text = f.read()
    for old, new in (text_edits or []):
        assert old in text, old
        text = text.replace(old, new)
    for key, value in (overrides or {}).items():
        pattern = re.compile(r"^%s = .*$" % re.escape(key), re.M)
        assert pattern.search(text), key
        text = pattern.sub("%s = %s" % (key, value), text, count=1)
    path = os.path.join(TMP, "sim-%d.toml" % time.monotonic_ns())
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


class Sim:
    def __init__(self, config, extra=()):
        self.config_path = config
        with open(config, "rb") as f:
            self.cfg = tomllib.load(f)
        self.proc = subprocess.Popen(
            [ARGS.sim, "--config", config, "--port", "0", "--no-links", *extra],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        ready, _, _ = select.select([self.proc.stdout], [], [], 10)
        assert ready, "no ready line within 10 s"
        line = self.proc.stdout.readline().decode()
        self.ready = json.loads(line)
        assert self.ready["ready"] is True, line
        kind, _, rest = self.ready["modbus"].partition(":")
        self.modbus_kind = kind
        if kind == "tcp":
            self.port = int(rest.rsplit(":", 1)[1])
        else:
            self.rtu_path = rest
        self.imu_path = self.ready["imu"].split(":", 1)[1]

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            rc = self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise AssertionError("sim_stand did not exit within 5 s of SIGTERM")
        err = self.proc.stderr.read().decode()
        assert rc == 0, "exit status %d: %s" % (rc, err)
        return err

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.proc.poll() is None:
            if exc[0] is None:
                self.stop()
            else:
                self.proc.kill()


def truth(config):
    out = subprocess.run([ARGS.sim, "--config", config, "--print-truth"], check=True,
                         capture_output=True).stdout
    return json.loads(out)


# ---------------------------------------------------------------- Modbus through mbpoll

def mbpoll(sim, table_type, address, count=1, write=None, timeout_s=1.0):
    """Runs mbpoll once; returns the values read (or None for a write)."""
    cmd = ["mbpoll", "-0", "-1", "-a", str(sim.cfg["table"].get("unit_id", 1)), "-t", table_type,
           "-r", str(address), "-o", str(timeout_s)]
    if write is None:
        cmd += ["-c", str(count)]
    if table_type.endswith(":int") or table_type.endswith(":float"):
        cmd.append("-B")  # the config's word_order "big": high word first
    if sim.modbus_kind == "tcp":
        cmd += ["-m", "tcp", "-p", str(sim.port), "127.0.0.1"]
    else:
        parity = {"N": "none", "E": "even", "O": "odd"}[sim.cfg["table"].get("parity", "E")]
        cmd += ["-m", "rtu", "-b", str(sim.cfg["table"]["baud"]), "-P", parity, sim.rtu_path]
    if write is not None:
        cmd += ["--"] + [str(v) for v in write]  # a negative value is not an option
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=20)
    if p.returncode != 0:
        raise AssertionError("mbpoll failed (%d): %s %s" % (p.returncode, p.stdout, p.stderr))
    if write is not None:
        assert "Written" in p.stdout, p.stdout
        return None
    values = [int(m.group(1)) for m in re.finditer(r"^\[\d+\]:\s+(-?\d+)", p.stdout, re.M)]
    assert len(values) == count, p.stdout
    return values


def reg_type(spec):
    kind = {"holding": "4", "input": "3"}[spec["kind"]]
    if spec["type"] in ("int32", "uint32"):
        return kind + ":int"
    assert spec["type"] in ("int16", "uint16"), spec
    return kind


def read_value(sim, spec):
    raw = mbpoll(sim, reg_type(spec), spec["register"])[0]
    if spec["type"] == "uint16" and raw < 0:
        raw += 65536
    if spec["type"] == "int16" and raw > 32767:
        raw -= 65536
    return raw * spec.get("scale", 1.0)


def write_value(sim, spec, value):
    mbpoll(sim, reg_type(spec), spec["register"], write=[round(value / spec.get("scale", 1.0))])


def status_bits(sim, axis):
    word = int(round(read_value(sim, axis["status"])))
    st = axis["status"]
    out = {"in_position": (word >> st["in_position_bit"]) & 1,
           "fault": (word >> st["fault_bit"]) & 1,
           "interlock_ok": (word >> st["interlock_ok_bit"]) & 1 if "interlock_ok_bit" in st
           else None}
    if "watchdog_bit" in st:
        out["watchdog"] = (word >> st["watchdog_bit"]) & 1
    return out


def angle_diff(a, b):
    """a − b folded into [−180°, 180°): an encoder with modulo_deg reads 0 ≤ angle < 360."""
    return (a - b + 180.0) % 360.0 - 180.0


def wait_status(sim, axis, key, value, timeout_s):
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        if status_bits(sim, axis)[key] == value:
            return True
        time.sleep(0.1)
    return False


def check_registers(sim):
    """Reads and moves both axes exactly as the config describes the register map."""
    sim_truth = truth(sim.config_path)
    for axis in sim.cfg["table"]["axis"]:
        name = axis["name"]
        bias = sim_truth["table"]["axes"][name]["bias_arcsec"]
        enc_sigma = sim_truth["table"]["axes"][name]["encoder_noise_arcsec"]
        rnd = sim_truth["table"]["axes"][name]["random_arcsec"]
        # Powered up holding commanded 0: true angle = bias; encoder adds its noise (5σ) and
        # the register's resolution.
        lsb = axis["encoder"]["scale"] * 3600
        modulo = axis["encoder"].get("modulo_deg")
        raw = read_value(sim, axis["encoder"])
        if modulo:
            assert 0.0 <= raw < modulo, (name, raw)
        enc = angle_diff(raw, 0.0) * 3600
        assert abs(enc - bias) <= 5 * enc_sigma + lsb, (name, enc, bias)
        bits = status_bits(sim, axis)
        bits.pop("watchdog", None)
        assert bits == {"in_position": 1, "fault": 0, "interlock_ok": 1}, (name, bits)
        # A move: target, then command = move; in_position once it holds.
        target = 30.0 if name == "outer" else -20.0
        write_value(sim, axis["target"], target)
        # holding registers read back what was written (to the register resolution)
        assert abs(read_value(sim, axis["target"]) - target) < axis["target"]["scale"]
        write_value(sim, axis["command"], axis["command"]["move"])
        assert status_bits(sim, axis)["in_position"] == 0, name
        assert wait_status(sim, axis, "in_position", 1, 10.0), name + " never in position"
        err = angle_diff(read_value(sim, axis["encoder"]), target) * 3600
        # true = commanded + bias + N(0, random²): 6σ of the random part plus the encoder's.
        assert abs(err - bias) <= 6 * rnd + 5 * enc_sigma + lsb, (name, err, bias)
    # A rate step on the inner axis, then stop.
    inner = sim.cfg["table"]["axis"][1]
    write_value(sim, inner["rate"], 30.0)
    write_value(sim, inner["command"], inner["command"]["rate"])
    assert wait_status(sim, inner, "in_position", 1, 5.0), "rate never reached"
    a1 = read_value(sim, inner["encoder"])
    time.sleep(0.5)
    a2 = read_value(sim, inner["encoder"])
    assert (a2 - a1) % 360 > 5.0, (a1, a2)  # it turns (30°/s for ≥ 0.5 s)
    write_value(sim, inner["command"], inner["command"]["stop"])
    assert wait_status(sim, inner, "in_position", 1, 5.0)
    a3 = read_value(sim, inner["encoder"])
    time.sleep(0.3)
    assert abs(read_value(sim, inner["encoder"]) - a3) < 0.01, "still turning after stop"


def case_mbpoll_tcp():
    with Sim(make_config()) as sim:
        assert sim.modbus_kind == "tcp"
        check_registers(sim)


def case_mbpoll_rtu():
    cfg = make_config(text_edits=[(
        'transport = "modbus-tcp"   # or "modbus-rtu" with device, baud, parity instead of host, port\n'
        'host = "127.0.0.1"\nport = 1502',
        'transport = "modbus-rtu"\ndevice = "%s/table-rtu"\nbaud = 115200\nparity = "N"' % TMP)])
    with Sim(cfg) as sim:
        assert sim.modbus_kind == "rtu" and sim.rtu_path.startswith("/dev/pts/"), sim.ready
        check_registers(sim)


# ---------------------------------------------------------------- raw Modbus TCP client

class RawModbus:
    def __init__(self, port):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=2)
        self.tid = 0

    def read_input(self, address, count, timeout_s=0.5):
        """Returns ('ok', values) | ('exception', code) | ('timeout', None) | ('closed', None)."""
        self.tid = (self.tid + 1) & 0xFFFF
        pdu = struct.pack(">BHH", 4, address, count)
        try:
            self.sock.sendall(struct.pack(">HHHB", self.tid, 0, len(pdu) + 1, 1) + pdu)
            self.sock.settimeout(timeout_s)
            head = self._recv(7)
        except socket.timeout:
            return ("timeout", None)
        except (ConnectionResetError, BrokenPipeError):
            return ("closed", None)  # the server closed it: our request met a reset
        if head is None:
            return ("closed", None)
        tid, _, length, _ = struct.unpack(">HHHB", head)
        body = self._recv(length - 1)
        assert tid == self.tid, "reply to another transaction"
        if body[0] & 0x80:
            return ("exception", body[1])
        return ("ok", list(struct.unpack(">%dH" % count, body[2:2 + 2 * count])))

    def _recv(self, n):
        out = b""
        while len(out) < n:
            chunk = self.sock.recv(n - len(out))
            if not chunk:
                return None
            out += chunk
        return out


def fresh_reply(port, timeout_s=0.5):
    """A new connection each time: a swallowed request leaves its reply pending forever."""
    c = RawModbus(port)
    r = c.read_input(0, 2, timeout_s)
    c.sock.close()
    return r[0]


def case_fault_modbus_timeout():
    with Sim(make_config({"modbus_timeout_percent": "50.0"})) as sim:
        n = 40
        outcomes = [fresh_reply(sim.port, 0.3) for _ in range(n)]
        timeouts = outcomes.count("timeout")
        # Binomial(40, 0.5): σ = 3.2, 4σ ≈ 13.
        assert abs(timeouts - n / 2) <= 13, outcomes
        assert outcomes.count("ok") == n - timeouts, outcomes
        err = sim.stop()
        assert "%d swallowed" % timeouts in err, err


def case_fault_modbus_exception():
    with Sim(make_config({"modbus_exception_percent": "100.0"})) as sim:
        c = RawModbus(sim.port)
        for _ in range(5):
            assert c.read_input(0, 2) == ("exception", 4)  # server device failure


def case_fault_drop_after_requests():
    with Sim(make_config({"drop_connection_after_requests": "3"})) as sim:
        c = RawModbus(sim.port)
        assert [c.read_input(0, 2)[0] for _ in range(3)] == ["ok"] * 3
        assert c.read_input(0, 2)[0] == "closed"
        c2 = RawModbus(sim.port)  # a new connection is served again
        assert c2.read_input(0, 2)[0] == "ok"


def case_fault_drop_every():
    with Sim(make_config({"drop_connection_every_s": "1.0"})) as sim:
        c = RawModbus(sim.port)
        t0 = time.monotonic()
        while time.monotonic() - t0 < 5:
            r = c.read_input(0, 2)[0]
            if r == "closed":
                break
            assert r == "ok"
            time.sleep(0.05)
        assert r == "closed", "connection never dropped"
        assert time.monotonic() - t0 <= 2.5


def case_fault_mid_move():
    with Sim(make_config({"fault_axis": '"outer"', "fault_on_move": "1"})) as sim:
        outer = sim.cfg["table"]["axis"][0]
        write_value(sim, outer["target"], 90.0)
        write_value(sim, outer["command"], outer["command"]["move"])
        assert wait_status(sim, outer, "fault", 1, 5.0), "no fault bit"
        time.sleep(1.0)  # braking
        angle = read_value(sim, outer["encoder"])
        # Fault half-way (45°, at √(2·120·45) = 104°/s), then the quick stop at 4·120°/s² takes
        # another 11°: it stops near 56°, well short of 90°.
        assert 40.0 < angle < 89.0, angle
        bits = status_bits(sim, outer)
        assert bits["in_position"] == 0 and bits["fault"] == 1 and bits["watchdog"] == 0, bits
        # A faulted drive ignores moves; the fault is latched: stop does not clear it, the
        # reset code does.
        write_value(sim, outer["command"], outer["command"]["stop"])
        assert status_bits(sim, outer)["fault"] == 1
        write_value(sim, outer["command"], outer["command"]["reset"])
        assert status_bits(sim, outer)["fault"] == 0


def case_fault_never_in_position():
    with Sim(make_config({"never_in_position_axis": '"inner"'})) as sim:
        inner = sim.cfg["table"]["axis"][1]
        write_value(sim, inner["target"], 30.0)
        write_value(sim, inner["command"], inner["command"]["move"])
        assert not wait_status(sim, inner, "in_position", 1, 3.0)
        assert abs(read_value(sim, inner["encoder"]) - 30.0) >= 0.04


def case_fault_heartbeat():
    with Sim(make_config()) as sim:
        hb = sim.cfg["table"]["heartbeat"]
        spec = {"register": hb["register"], "kind": "holding", "type": "uint16"}
        outer = sim.cfg["table"]["axis"][0]
        for k in range(1, 4):  # a live counter arms the watchdog
            write_value(sim, spec, k)
            time.sleep(hb["period_ms"] / 2000)
        assert status_bits(sim, outer)["fault"] == 0
        # 5 missed periods of 200 ms: 1 s; wait 2 s.
        time.sleep(2.0)
        for axis in sim.cfg["table"]["axis"]:
            bits = status_bits(sim, axis)
            assert bits["fault"] == 1 and bits["watchdog"] == 1, (axis["name"], bits)
        # Latched: a live counter again does not clear it, the reset code does.
        write_value(sim, spec, 10)
        write_value(sim, outer["command"], outer["command"]["stop"])
        assert status_bits(sim, outer)["fault"] == 1
        write_value(sim, outer["command"], outer["command"]["reset"])
        bits = status_bits(sim, outer)
        assert bits["fault"] == 0 and bits["watchdog"] == 0, bits


# ---------------------------------------------------------------- the IMU pty

def open_raw(path):
    fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
    tty.setraw(fd)
    return fd


def capture(path, seconds, send=b"O\r"):
    fd = open_raw(path)
    termios.tcflush(fd, termios.TCIFLUSH)  # nothing stale from before we opened
    if send:
        os.write(fd, send)
    out = bytearray()
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        r, _, _ = select.select([fd], [], [], 0.1)
        if r:
            out += os.read(fd, 65536)
    os.write(fd, b"C\r")
    os.close(fd)
    return bytes(out)


def case_delivery_period():
    # [sim] delivery_ms = 16, an FTDI bridge's default latency timer: the host must see the
    # stream in bursts 16 ms apart (at 1 ms, the default, reads come ~1 ms apart). A loaded
    # machine can only make the gaps longer, so the bound is from below.
    with Sim(make_config({"delivery_ms": "16.0"})) as sim:
        fd = open_raw(sim.imu_path)
        termios.tcflush(fd, termios.TCIFLUSH)
        os.write(fd, b"O\r")
        reads = []
        t_end = time.monotonic() + 1.5
        while time.monotonic() < t_end:
            r, _, _ = select.select([fd], [], [], 0.1)
            if r:
                n = len(os.read(fd, 65536))
                reads.append((time.monotonic(), n))
        os.write(fd, b"C\r")
        os.close(fd)
    reads = [x for x in reads if x[0] > reads[0][0] + 0.2]  # past the open's reply
    assert len(reads) >= 20, "only %d reads in 1.3 s: the stream stopped" % len(reads)
    gaps = sorted(b[0] - a[0] for a, b in zip(reads, reads[1:]))
    median_ms = 1e3 * gaps[len(gaps) // 2]
    assert median_ms >= 12.0, "reads %.1f ms apart (median), not in 16 ms bursts" % median_ms
    print("delivery_period: %d reads, median gap %.1f ms" % (len(reads), median_ms))


def signal_value(data, sig):
    """physical value of one [[imu.signal]] in a frame's data (Intel byte order)."""
    assert sig.get("byte_order", "little") == "little", "test decodes Intel signals only"
    raw = int.from_bytes(bytes(data) + bytes(8 - len(data)), "little")
    start, length = sig["start_bit"], sig["length"]
    v = (raw >> start) & ((1 << length) - 1)
    if sig.get("signed", True) and v >> (length - 1):
        v -= 1 << length
    return v * sig.get("scale", 1.0) + sig.get("offset", 0.0)


def dcm_from_stand(cfg, angles_deg):
    """docs/configuration.md: A = A_mount·A_n(θ_n)…A_1(θ_1)·A_base, A_i(θ) = R(axis_i, θ)ᵀ (base and mount
    are identity in sim.toml; asserted)."""
    for k in ("base", "mount"):
        assert all(v == 0 for v in cfg["stand"][k].values()), k

    def rot(axis, deg):
        n = np.asarray(axis, float) / np.linalg.norm(axis)
        t = np.radians(deg)
        K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
        return np.eye(3) * np.cos(t) + np.sin(t) * K + (1 - np.cos(t)) * np.outer(n, n)

    A = np.eye(3)
    for axis, deg in zip(cfg["table"]["axis"], angles_deg):
        A = rot(axis["axis"], deg).T @ A
    return A


def check_against_truth(sim, t, samples, counters, counter_modulus):
    """Decoded samples at rest after power-up against the truth model, computed here."""
    n = len(samples)
    assert n >= 800, "only %d samples" % n
    # Counter: consecutive, wrapping at its width (no loss configured).
    gaps = [(b - a) % counter_modulus for a, b in zip(counters, counters[1:])]
    assert all(g == 1 for g in gaps), "counter gaps: %s" % sorted(set(gaps))
    assert all(abs(s["temperature"] - 24.5) < 0.006 for s in samples)
    acc = np.array([[s["acc_x"], s["acc_y"], s["acc_z"]] for s in samples])
    gyro = np.array([[s["gyro_x"], s["gyro_y"], s["gyro_z"]] for s in samples])
    # At rest after power-up: true angles = commanded 0 + bias.
    angles = [t["table"]["axes"][a["name"]]["bias_arcsec"] / 3600 for a in sim.cfg["table"]["axis"]]
    A = dcm_from_stand(sim.cfg, angles)
    lat = np.radians(t["site"]["latitude_deg"])
    omega = 7.2921150e-5 * np.array([0, np.cos(lat), np.sin(lat)])
    f = A @ np.array([0, 0, t["site"]["gravity_mps2"]])
    for name, data, x in (("accelerometer", acc, f), ("gyroscope", gyro, A @ omega)):
        tr = t[name]
        M = np.array(tr["misalignment"])
        expected = (np.eye(3) + M) @ x + np.array(tr["bias"])
        # Noise of the mean: white density·√rate/√n, the Gauss–Markov bias (about constant over
        # a few seconds: one σ_bi), the signal's LSB; 4σ.
        noise = tr["noise"]
        white = noise["white"] * np.sqrt(sim.ready["rate_hz"])
        tol = 4 * np.sqrt(white ** 2 / n + noise["bias_instability"] ** 2 +
                          noise["quantization"] ** 2 / 12 / n) + 1e-6
        err = data.mean(axis=0) - expected
        assert np.all(np.abs(err) <= tol), (name, err, tol)
        sd = data.std(axis=0)
        # Sample σ ≈ the white σ (quantization adds q²/12): 4/√(2n) relative, plus 2 %.
        rel = np.sqrt(white ** 2 + noise["quantization"] ** 2 / 12) / sd - 1
        assert np.all(np.abs(rel) <= 4 / np.sqrt(2 * n) + 0.02), (name, sd, white)
    return n


def case_slcan_truth():
    import can  # python-can's slcan interface, reading from the pty like a real adapter

    # python-can's slcan reads one byte per call: at 1 kHz (≈100 kB/s) it falls behind on a
    # busy machine, so this case runs the stream at 200 Hz (the C++ drivers take 1 kHz+).
    cfg_path = make_config({"imu_rate_hz": "200.0"})
    t = truth(cfg_path)
    with Sim(cfg_path) as sim:
        signals = sim.cfg["imu"]["signal"]
        bus = can.Bus(interface="slcan", channel=sim.imu_path, bitrate=sim.cfg["imu"]["can_bitrate"],
                      sleep_after_open=0.2)
        samples, current, counters = [], {}, []
        t_end = time.monotonic() + 8.0
        while time.monotonic() < t_end and len(samples) < 1000:
            msg = bus.recv(1.0)
            if msg is None:
                continue
            for sig in signals:
                if sig["frame"] == msg.arbitration_id:
                    current[sig["quantity"]] = signal_value(msg.data, sig)
            if msg.arbitration_id == sim.cfg["imu"]["sample_frame"]:
                if len(current) == len(signals):
                    samples.append(dict(current))
                    counters.append(int(current["counter"]))
                current = {}
        bus.shutdown()
    n = check_against_truth(sim, t, samples, counters, 65536)
    print("slcan_truth: %d samples match the truth model" % n)


SERIAL_IMU = """[imu]
transport = "serial"
device = "/tmp/calstand-sim/imu-serial"
baud = 921600

[imu.serial_frame]
sync = "AA55"
length = 32
checksum = "crc16-ccitt-false"
byte_order = "little"
field = [
  {quantity = "acc_x", offset = 2, type = "int32", scale = 1.0e-6},
  {quantity = "acc_y", offset = 6, type = "int32", scale = 1.0e-6},
  {quantity = "acc_z", offset = 10, type = "int32", scale = 1.0e-6},
  {quantity = "gyro_x", offset = 14, type = "int32", scale = 1.0e-7},
  {quantity = "gyro_y", offset = 18, type = "int32", scale = 1.0e-7},
  {quantity = "gyro_z", offset = 22, type = "int32", scale = 1.0e-7},
  {quantity = "counter", offset = 26, type = "uint16", scale = 1.0},
  {quantity = "temperature", offset = 28, type = "int16", scale = 0.01},
]

[imu.noise]
"""


def replace_imu_section(text_new):
    with open(os.path.join(ARGS.source, "config", "sim.toml"), encoding="utf-8") as f:
        text = f.read()
    start, end = text.index("[imu]\n"), text.index("[imu.noise]\n") + len("[imu.noise]\n")
    return [(text[start:end], text_new)]


def crc16_ccitt_false(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def case_serial_truth():
    cfg_path = make_config(text_edits=replace_imu_section(SERIAL_IMU))
    t = truth(cfg_path)
    with Sim(cfg_path) as sim:
        assert sim.ready["imu"].startswith("serial:/dev/pts/"), sim.ready
        raw = capture(sim.imu_path, 2.5, send=None)
        fields = sim.cfg["imu"]["serial_frame"]["field"]
        fmt = {"int32": "<i", "uint16": "<H", "int16": "<h"}
        samples, counters, i = [], [], raw.find(b"\xaa\x55")
        while 0 <= i and i + 32 <= len(raw):
            frame = raw[i:i + 32]
            if frame[:2] == b"\xaa\x55" and \
                    crc16_ccitt_false(frame[2:30]) == struct.unpack("<H", frame[30:32])[0]:
                s = {f["quantity"]: struct.unpack_from(fmt[f["type"]], frame, f["offset"])[0] *
                     f["scale"] for f in fields}
                samples.append(s)
                counters.append(int(s["counter"]))
                i += 32
            else:
                i = raw.find(b"\xaa\x55", i + 1)
        # Only the very first bytes (the reader attached mid-frame) may fail to parse.
        assert len(samples) * 32 >= len(raw) - 64, (len(samples), len(raw))
        n = check_against_truth(sim, t, samples, counters, 65536)
    print("serial_truth: %d frames match the truth model" % n)


def case_socketcan_unavailable():
    cfg = make_config(text_edits=[(
        'transport = "slcan"        # "slcan" (serial CAN adapter), "socketcan" (interface = "can0"), "serial"\n'
        'device = "/tmp/calstand-sim/imu-slcan"',
        'transport = "socketcan"\ninterface = "can0"')])
    p = subprocess.run([ARGS.sim, "--config", cfg, "--port", "0", "--no-links"],
                       capture_output=True, text=True, timeout=10)
    # This kernel (a container) has no AF_CAN, or no can0: either way a clear message, status 1.
    assert p.returncode == 1, (p.returncode, p.stdout, p.stderr)
    assert "SocketCAN is not available" in p.stderr or "CAN interface can0" in p.stderr, p.stderr
    assert p.stdout == "", "no ready line when an endpoint failed"


def split_samples(raw, sample_frame_hex, counter_of):
    """{counter: bytes of that sample's lines}, skipping the first (partial) group."""
    groups, cur = {}, b""
    first = True
    for line in raw.split(b"\r"):
        if not line:
            continue
        cur += line + b"\r"
        if line[:1] == b"t" and line[1:4].decode().upper() == sample_frame_hex:
            if not first:
                groups[counter_of(line)] = cur
            first = False
            cur = b""
    return groups


def case_determinism():
    def run(seed):
        cfg = make_config({"seed": str(seed)})
        with Sim(cfg) as sim:
            raw = capture(sim.imu_path, 2.0)
            sf = "%03X" % sim.cfg["imu"]["sample_frame"]
            return split_samples(raw, sf, lambda line: int.from_bytes(
                bytes.fromhex(line[5:9].decode()), "little"))

    a, b, c = run(11), run(11), run(12)
    common = sorted(set(a) & set(b))
    # Both captures start wherever the reader attached; every sample index present in both
    # must be the same bytes.
    assert len(common) >= 500, "only %d common samples" % len(common)
    differing = [k for k in common if a[k] != b[k]]
    assert not differing, "seed 11 twice: %d of %d samples differ" % (len(differing), len(common))
    common_c = sorted(set(a) & set(c))
    assert common_c and all(a[k] != c[k] for k in common_c[:100]), "seed 12 gave seed 11's bytes"
    print("determinism: %d samples byte-identical" % len(common))


def slcan_line_ok(line):
    """A well-formed standard data frame line (without '\\r')."""
    if not re.fullmatch(rb"t[0-9A-F]{3}[0-8][0-9A-F]*", line):
        return False
    return len(line) == 5 + 2 * int(line[4:5])


def case_fault_can_loss():
    with Sim(make_config({"can_loss_percent": "20.0"})) as sim:
        raw = capture(sim.imu_path, 2.0)
        sf = b"t%03X" % sim.cfg["imu"]["sample_frame"]
        per_sample = len({s["frame"] for s in sim.cfg["imu"]["signal"]})
    lines = [l for l in raw.split(b"\r") if l.startswith(b"t")]
    assert all(slcan_line_ok(l) for l in lines)
    marks = [i for i, l in enumerate(lines) if l.startswith(sf)]
    counters = [int.from_bytes(bytes.fromhex(lines[i][5:9].decode()), "little") for i in marks]
    # Frames of the samples after the first received sample frame up to the last one.
    sent = per_sample * ((counters[-1] - counters[0]) % 65536)
    received = marks[-1] - marks[0]
    frac = 1 - received / sent
    # ~8000 frames at 20 %: σ = 0.45 %; the window's edges (a lost first or last sample frame
    # moves them by a sample) add up to 2·4 frames: 4σ + 0.2 %.
    assert abs(frac - 0.20) <= 0.02, frac
    # Lost sample frames show as counter gaps.
    gaps = sum(1 for a, b in zip(counters, counters[1:]) if (b - a) % 65536 != 1)
    assert gaps > 0


def case_fault_can_corrupt():
    with Sim(make_config({"can_corrupt_percent": "10.0"})) as sim:
        raw = capture(sim.imu_path, 2.0)
    lines = [l for l in raw.split(b"\r")[1:-1] if l]  # drop the edges and the ack
    bad = sum(1 for l in lines if not slcan_line_ok(l))
    frac = bad / len(lines)
    # ~8000 lines at 10 %: σ = 0.34 %, 4σ ≈ 1.4 %.
    assert abs(frac - 0.10) <= 0.014, (frac, len(lines))


def case_fault_imu_stall():
    cfg = make_config({"imu_stall_after_s": "1.0", "imu_stall_for_s": "1.0",
                       "slcan_wait_open": "false"})
    with Sim(cfg) as sim:
        fd = open_raw(sim.imu_path)
        t0 = time.monotonic()
        last_t, last_c, jump, silence = None, None, None, 0.0
        buf = b""
        while time.monotonic() - t0 < 3.5:
            r, _, _ = select.select([fd], [], [], 0.05)
            now = time.monotonic()
            if not r:
                continue
            buf += os.read(fd, 65536)
            *lines, buf = buf.split(b"\r")
            for l in lines:
                if l[:4] != b"t104":
                    continue
                c = int.from_bytes(bytes.fromhex(l[5:9].decode()), "little")
                if last_c is not None and (c - last_c) % 65536 != 1:
                    jump = (last_c, c)
                    silence = now - last_t
                last_c, last_t = c, now
        os.close(fd)
    # Samples with t in [1 s, 2 s) are not emitted: at 1 kHz indices 1000 … 1999. The reader
    # may attach after sample 0 but before 1000 (the sim's first second).
    assert jump == (999, 2000), jump
    assert silence >= 0.8, silence


def case_sigterm_and_links():
    link_dir = os.path.join(TMP, "links")
    cfg = make_config(text_edits=[('device = "/tmp/calstand-sim/imu-slcan"',
                                   'device = "%s/imu-slcan"' % link_dir)])
    proc = subprocess.Popen([ARGS.sim, "--config", cfg, "--port", "0"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    ready = json.loads(proc.stdout.readline())
    link = os.path.join(link_dir, "imu-slcan")
    assert ready["imu_link"] == link and os.readlink(link) == ready["imu"].split(":", 1)[1]
    t0 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=5) == 0
    assert time.monotonic() - t0 < 2.0
    assert not os.path.lexists(link), "link left behind"


def case_bad_config():
    cfg = make_config(text_edits=[("settle_tau_s = 0.15", "settle_tau_s = 0.15\nsettle_taus = 1")])
    p = subprocess.run([ARGS.sim, "--config", cfg], capture_output=True, text=True, timeout=10)
    assert p.returncode == 1, p.returncode
    line = next(i + 1 for i, l in enumerate(open(cfg)) if l.startswith("settle_taus"))
    assert "%s:%d: sim.table.settle_taus: unknown key" % (cfg, line) in p.stderr, p.stderr


CASES = {name[5:]: fn for name, fn in globals().items() if name.startswith("case_")}


def main():
    global ARGS, TMP
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("case", choices=sorted(CASES))
    ARGS = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="sim-accept-") as tmp:
        TMP = tmp
        CASES[ARGS.case]()
    print("PASS", ARGS.case)


if __name__ == "__main__":
    sys.exit(main())
