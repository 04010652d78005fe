#!/usr/bin/python3
"""End-to-end tests of standd: the real standd and sim_stand binaries over real sockets and
ptys (Modbus TCP or RTU on a pty, SLCAN on a pty), driven with curl on the Unix socket.

    e2e_standd.py --standd BUILD/daemon/standd --sim BUILD/sim_stand/sim_stand --source SRC CASE

Each case derives its config from config/sim.toml (sim_stand runs with --port 0 --no-links;
the standd config gets the port and pty paths from sim_stand's ready line), runs in its own
temporary state directory, and checks what a user would see: session states over the API,
the files of the session directory, the process's exit, the table's registers (read with
mbpoll, independently of standd) and, for results, sim_stand's --print-truth.
Exit status 0 = pass; a failed check raises and says why.
"""

import argparse
import csv as csv_module
import json
import os
import re
import select
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time

ARGS = None
TMP = None

# ---------------------------------------------------------------- configs and processes

RTU_EDIT = (
    'transport = "modbus-tcp"   # or "modbus-rtu" with device, baud, parity instead of host, port\n'
    'host = "127.0.0.1"\nport = 1502',
    'transport = "modbus-rtu"\ndevice = "{tmp}/table-rtu"\nbaud = 115200\nparity = "N"')


def sim_text(overrides=None, rtu=False, tmp=None):
    """config/sim.toml with `key = value` lines replaced (first occurrence of each key); its
    socket, state and plans in `tmp` (default TMP: one stand per case, unless a case runs two)."""
    TMP = tmp or globals()["TMP"]
    with open(os.path.join(ARGS.source, "config", "sim.toml"), encoding="utf-8") as f:
        text = f.read()
    text = text.replace('api = "unix:/run/standd/api.sock"', 'api = "unix:%s/api.sock"' % TMP)
    text = text.replace('state_dir = "/tmp/calstand-sim/state"', 'state_dir = "%s/state"' % TMP)
    text = text.replace('plans_dirs = ["/etc/standd/plans", "/usr/share/standd/plans"]',
                        'plans_dirs = ["%s/plans", "%s/plans"]' % (TMP, ARGS.source))
    if rtu:
        assert RTU_EDIT[0] in text
        text = text.replace(RTU_EDIT[0], RTU_EDIT[1].format(tmp=TMP))
    for key, value in (overrides or {}).items():
        pattern = re.compile(r"^%s = .*$" % re.escape(key), re.M)
        assert pattern.search(text), key
        text = pattern.sub("%s = %s" % (key, value), text, count=1)
    return text


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


class Sim:
    def __init__(self, text, links=False, tmp=None):
        """links: sim_stand symlinks the config's device paths to its ptys (they then survive
        a power cycle); otherwise standd gets the pty paths of the ready line. tmp: the
        stand's directory (default TMP)."""
        self.tmp = TMP = tmp or globals()["TMP"]
        self.text = text
        self.links = links
        self.config = write(os.path.join(TMP, "sim.toml"), text)
        self.stderr_path = os.path.join(TMP, "sim.stderr")
        self.proc = subprocess.Popen(
            [ARGS.sim, "--config", self.config, "--port", "0"] + ([] if links else ["--no-links"]),
            stdout=subprocess.PIPE, stderr=open(self.stderr_path, "wb"))
        ready, _, _ = select.select([self.proc.stdout], [], [], 10)
        assert ready, "sim_stand: no ready line within 10 s"
        self.ready = json.loads(self.proc.stdout.readline().decode())
        kind, _, rest = self.ready["modbus"].partition(":")
        self.kind = kind
        self.port = int(rest.rsplit(":", 1)[1]) if kind == "tcp" else None
        self.rtu_path = rest if kind == "rtu" else None
        self.imu_path = self.ready["imu"].split(":", 1)[1]

    def standd_config(self):
        """The same file with the endpoints sim_stand chose (standd ignores [sim])."""
        TMP = self.tmp
        text = self.text
        if self.port is not None:
            text = re.sub(r"^port = 1502$", "port = %d" % self.port, text, count=1, flags=re.M)
        else:
            text = text.replace('device = "%s/table-rtu"' % TMP, 'device = "%s"' % self.rtu_path)
        if not self.links:
            text = re.sub(r'^device = "/tmp/calstand-sim/imu-slcan".*$', 'device = "%s"' % self.imu_path,
                          text, count=1, flags=re.M)
        return write(os.path.join(TMP, "standd.toml"), text)

    def travelled(self):
        """Each axis's lowest and highest true angle, from sim_stand's report at its exit."""
        self.stop()
        with open(self.stderr_path, encoding="utf-8", errors="replace") as f:
            err = f.read()
        return {m.group(1): (float(m.group(2)), float(m.group(3)))
                for m in re.finditer(r"axis (\w+) travelled (-?[\d.]+)\.\.(-?[\d.]+) deg", err)}

    def truth(self):
        out = subprocess.run([ARGS.sim, "--config", self.config, "--print-truth"], check=True,
                             capture_output=True).stdout
        return json.loads(out)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            self.proc.wait(timeout=10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()


class Standd:
    def __init__(self, config, env_extra=None, ready=True, tmp=None):
        self.tmp = TMP = tmp or globals()["TMP"]
        env = dict(os.environ)
        env.update(env_extra or {})
        self.log = open(os.path.join(TMP, "standd.log"), "ab")
        self.proc = subprocess.Popen([ARGS.standd, "--config", config], stdout=self.log,
                                     stderr=subprocess.STDOUT, env=env)
        self.sock = os.path.join(TMP, "api.sock")
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, "standd exited: %s" % self.log_text()
            if os.path.exists(self.sock):
                status, body = self.api("GET", "/v1/health")
                if status == 200 and body.get("table_connected") and body.get("imu_streaming"):
                    return
                if not ready and status == 503 and body.get("table_connected"):
                    return  # a stand that is up but degraded (a latched fault), as asked
            time.sleep(0.2)
        raise AssertionError("standd not up within 15 s: %s" % self.log_text())

    def log_text(self):
        with open(os.path.join(self.tmp, "standd.log"), "rb") as f:
            return f.read().decode(errors="replace")[-3000:]

    def api(self, method, path, body=None):
        cmd = ["curl", "-s", "-m", "10", "--unix-socket", self.sock, "-X", method,
               "-w", "\n%{http_code}", "http://localhost" + path]
        if body is not None:
            cmd += ["-H", "Content-Type: application/json", "--data-binary", json.dumps(body)]
        out = subprocess.run(cmd, capture_output=True, text=True).stdout
        text, _, code = out.rpartition("\n")
        try:
            doc = json.loads(text) if text.strip() else None
        except json.JSONDecodeError:
            doc = text
        return int(code or 0), doc

    def session(self, sid):
        status, body = self.api("GET", "/v1/sessions/" + sid)
        assert status == 200, (status, body)
        return body

    def wait(self, sid, pred, timeout_s, what):
        deadline = time.monotonic() + timeout_s
        last = None
        while time.monotonic() < deadline:
            s = self.session(sid)
            if s != last:
                print("  %s: state %s step %s/%s eta %.0f s %s" % (
                    sid, s["state"], s["step"], s["steps"], s["eta_s"], s.get("error", "")),
                    flush=True)
                last = s
            if pred(s):
                return s
            time.sleep(0.5)
        raise AssertionError("timeout waiting for %s: %s\n%s" % (what, last, self.log_text()))

    def wait_end(self, sid, timeout_s=300):
        return self.wait(sid, lambda s: s["state"] in ("done", "failed", "aborted", "interrupted"),
                         timeout_s, "the end of the session")

    def terminate(self, timeout_s=5.0):
        t0 = time.monotonic()
        self.proc.send_signal(signal.SIGTERM)
        rc = self.proc.wait(timeout=timeout_s)
        return rc, time.monotonic() - t0

    def kill(self):
        self.proc.kill()
        self.proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


# ---------------------------------------------------------------- plans and checks

def static_plan(name, dwell_s=1.0, settle_s=0.5, steps=None, extra="", tmp=None):
    """The 12 static attitudes of plans/demo.toml (accelerometer only); outer 180° sits
    exactly on max_deg. Written to the plans of `tmp` (default TMP)."""
    TMP = tmp or globals()["TMP"]
    lines = ['name = "%s"' % name, "settle_s = %g" % settle_s, "dwell_s = %g" % dwell_s,
             'calibrate = ["accelerometer"]', extra]
    attitudes = [(o, i) for o in (0, 90, 180, -90) for i in (30, 150, -90)]
    for outer, inner in attitudes[:steps]:
        lines += ["[[step]]", "angles_deg = {outer = %g, inner = %g}" % (outer, inner)]
    write(os.path.join(TMP, "plans", name + ".toml"), "\n".join(lines) + "\n")
    return name


def demo_plan_fast():
    """plans/demo.toml with 1.5 s dwell: both triads, still a complete plan."""
    with open(os.path.join(ARGS.source, "plans", "demo.toml"), encoding="utf-8") as f:
        text = f.read()
    text = text.replace('name = "demo"', 'name = "demo-fast"')
    text, n = re.subn(r"^dwell_s = [0-9.]+$", "dwell_s = 1.5", text, flags=re.M)
    assert n == 1, "plans/demo.toml: no dwell_s line"
    write(os.path.join(TMP, "plans", "demo-fast.toml"), text)
    return "demo-fast"


PARAMS = [("bias", i) for i in range(3)] + [("scale_error", i) for i in range(3)] + \
         [("nonorthogonality", k) for k in ("xy", "xz", "yz")]


def value(doc, group, key):
    return doc[group][key]


def within_sigma(result, truth, triad, n_sigma=4.0):
    """Every parameter of `triad` within n_sigma of truth; returns the worst |err|/σ."""
    est = result[triad]
    worst = 0.0
    for group, key in PARAMS:
        e = value(est, group, key)
        s = value(est["sigma"], group, key)
        t = value(truth[triad], group, key)
        assert e is not None and s is not None and s > 0, (triad, group, key, est)
        z = abs(e - t) / s
        worst = max(worst, z)
        assert z <= n_sigma, "%s.%s.%s: %.6g vs truth %.6g (σ %.3g, %.1fσ)" % (
            triad, group, key, e, t, s, z)
    return worst


def mbpoll_holding(sim, address, count=1):
    """Reads holding registers with mbpoll, independently of standd."""
    if sim.port is not None:
        target = ["-m", "tcp", "-p", str(sim.port), "127.0.0.1"]
    else:
        target = ["-m", "rtu", "-b", "115200", "-P", "none", sim.rtu_path]
    out = subprocess.run(["mbpoll", *target, "-a", "1", "-t", "4", "-r", str(address + 1),
                          "-c", str(count), "-1", "-0" if False else "-q"],
                         capture_output=True, text=True, timeout=10).stdout
    return [int(v) for v in re.findall(r"^\[\d+\]:\s+(-?\d+)", out, re.M)]


def table_commands_are_stop(sim):
    """Every axis's command register holds its stop value (standd commanded stop)."""
    import tomllib
    cfg = tomllib.loads(sim.text)
    for axis in cfg["table"]["axis"]:
        cmd = axis["command"]
        vals = mbpoll_holding(sim, cmd["register"])
        assert vals == [cmd["stop"]], (axis["name"], vals)


def positions_rows(sid):
    path = os.path.join(TMP, "state", "sessions", sid, "positions.csv")
    if not os.path.exists(path):
        return 0
    with open(path, encoding="utf-8") as f:
        return sum(1 for line in f if line.strip() and not line.startswith("#")) - 1


def create(st, plan, status=201, **extra):
    code, body = st.api("POST", "/v1/sessions", {"plan": plan, **extra})
    assert code == status, (code, body)
    return body.get("id") if isinstance(body, dict) else None


# ---------------------------------------------------------------- cases

def run_full_session(rtu=False, plan=None):
    with Sim(sim_text(rtu=rtu)) as sim:
        with Standd(sim.standd_config()) as st:
            plan = plan or static_plan("static12")
            sid = create(st, plan, dut="SN-E2E")
            s = st.wait_end(sid)
            assert s["state"] == "done", s
            code, result = st.api("GET", "/v1/sessions/%s/result" % sid)
            assert code == 200, (code, result)
            truth = sim.truth()
            worst = within_sigma(result, truth, "accelerometer")
            print("  accelerometer, encoder angles: worst %.2f σ" % worst)
            if "gyroscope" in plan or plan.startswith("demo"):
                print("  gyroscope, encoder angles: worst %.2f σ" % within_sigma(result, truth, "gyroscope"))
            assert len(result["variants"]) == 4
            code, csv = st.api("GET", "/v1/sessions/%s/positions.csv" % sid)
            assert code == 200 and csv.count("\n") == s["steps"] + 1, csv
            rc, dt = st.terminate()
            assert rc == 0 and dt < 5, (rc, dt)


def case_session_tcp():
    run_full_session()


def case_session_rtu():
    run_full_session(rtu=True)


def case_session_demo_both_triads():
    run_full_session(plan=demo_plan_fast())


def case_session_ftdi_bursts():
    """The IMU's data reach the host every 16 ms, an FTDI bridge's default latency timer: 16
    samples at a time at 1 kHz, then nothing. The probe's rate is still the true one within
    5 %, the positions hold their dwell's samples to within one burst (the median of the 12:
    a burst lost or doubled at every dwell's edge moves it by 16), and the session's
    accelerometer is within 4σ of sim_stand's truth. A single position may be short by more:
    samples are stamped back from the time their read completes, so a read that the host
    delays by D at the end of a dwell moves that dwell's last D of samples past its end (a
    fresh-clone test run, sessions beside the sanitizer compile, measured one at 941 of 1,000:
    D = 59 ms); each is held within 10 %, a tenth of a second of the stream."""
    burst_ms, rate_hz, dwell_s = 16.0, 1000.0, 1.0
    with Sim(sim_text({"delivery_ms": "%.1f" % burst_ms})) as sim:
        r = subprocess.run([ARGS.standd, "--config", sim.standd_config(), "--probe"],
                           capture_output=True, text=True, timeout=30)
        assert r.returncode == 0, r
        imu = json.loads(r.stdout)["imu"]
        print("  probe: %.1f Hz (true %.0f Hz)" % (imu["rate_hz"], rate_hz))
        assert abs(imu["rate_hz"] - rate_hz) <= 0.05 * rate_hz, imu
        with Standd(sim.standd_config()) as st:
            sid = create(st, static_plan("static12", dwell_s=dwell_s), dut="SN-FTDI")
            s = st.wait_end(sid)
            assert s["state"] == "done", s
            code, result = st.api("GET", "/v1/sessions/%s/result" % sid)
            assert code == 200, (code, result)
            print("  accelerometer: worst %.2f σ" % within_sigma(result, sim.truth(), "accelerometer"))
            code, csv = st.api("GET", "/v1/sessions/%s/positions.csv" % sid)
            assert code == 200, (code, csv)
            rows = list(csv_module.DictReader(l for l in csv.splitlines() if not l.startswith("#")))
            counts = [int(row["samples"]) for row in rows]
            print("  samples a position: %s" % counts)
            burst, expected = burst_ms * 1e-3 * rate_hz, dwell_s * rate_hz
            assert len(counts) == 12, counts
            assert abs(statistics.median(counts) - expected) <= burst + 1, counts
            assert all(abs(c - expected) <= 0.1 * expected for c in counts), counts
            rc, dt = st.terminate()
            assert rc == 0 and dt < 5, (rc, dt)


def case_designed_plan():
    """A plan from `standcal plan-design` for this stand (150 s of stand time, both triads) runs
    like any other: done, every parameter of both triads within 4σ of sim_stand's truth."""
    standcal = os.path.join(os.path.dirname(os.path.dirname(ARGS.standd)), "tools", "standcal")
    with Sim(sim_text()) as sim:
        cfg = sim.standd_config()
        out = os.path.join(TMP, "plans", "designed.toml")
        subprocess.run([standcal, "plan-design", "--config", cfg, "--budget-s", "150", "--settle-s",
                        "0.5", "--name", "designed", "--out", out], check=True)
        with open(out, encoding="utf-8") as f:
            text = f.read()
        assert "rate_dps" in text and 'calibrate = ["accelerometer", "gyroscope"]' in text, text
        with Standd(cfg) as st:
            sid = create(st, "designed", dut="SN-DESIGNED")
            s = st.wait_end(sid)
            assert s["state"] == "done", s
            code, result = st.api("GET", "/v1/sessions/%s/result" % sid)
            assert code == 200, (code, result)
            truth = sim.truth()
            for triad in ("accelerometer", "gyroscope"):
                print("  %s: worst %.2f σ" % (triad, within_sigma(result, truth, triad)))


def case_kill9_resume():
    """kill -9 mid-session; the drives' watchdog latches a fault (the restart comes after the
    watchdog time, as under systemd's RestartSec): health is degraded, resume answers 409 naming
    the fault, POST /v1/stand/reset clears it, resume runs to done within 4σ."""
    with Sim(sim_text()) as sim:
        config = sim.standd_config()
        with Standd(config) as st:
            sid = create(st, static_plan("static12"))
            st.wait(sid, lambda s: s["step"] >= 3, 120, "3 finished steps")
            st.kill()  # SIGKILL: no chance to clean up
        done_before = positions_rows(sid)
        assert done_before >= 3, done_before
        time.sleep(1.5)  # the drives' watchdog: 5 missed heartbeats of 200 ms
        with Standd(config, ready=False) as st:
            code, h = st.api("GET", "/v1/health")
            assert code == 503 and h["status"] == "degraded", (code, h)
            assert {f["axis"] for f in h["faults"]} == {"outer", "inner"}, h
            s = st.session(sid)
            assert s["state"] == "interrupted", s
            assert s["step"] == done_before, (s, done_before)
            code, body = st.api("POST", "/v1/sessions/%s/resume" % sid)
            assert code == 409 and "latched fault" in body["error"] and "watchdog" in body["error"], (code, body)
            code, body = st.api("POST", "/v1/stand/reset")
            assert code == 200 and sorted(body["cleared"]) == ["inner", "outer"], (code, body)
            print("  after the restart: health 503, resume 409, reset cleared %s" % body["cleared"])
            code, body = st.api("POST", "/v1/sessions/%s/resume" % sid)
            assert code == 202, (code, body)
            s = st.wait_end(sid)
            assert s["state"] == "done", s
            assert positions_rows(sid) == 12
            code, result = st.api("GET", "/v1/sessions/%s/result" % sid)
            worst = within_sigma(result, sim.truth(), "accelerometer")
            print("  after kill -9, reset and resume: worst %.2f σ" % worst)
            st.terminate()


def limited_outer(text, limit=720.0):
    """The reference stand with a cable wrap on the outer axis instead of slip rings."""
    old = ("continuous = true\nmax_rate_dps = 200.0       # rate steps above this are refused by plan "
           "validation\nmax_accel_dps2 = 120.0")
    assert old in text, "config/sim.toml changed"
    return text.replace(old, "min_deg = %g\nmax_deg = %g\nmax_rate_dps = 200.0\nmax_accel_dps2 = 100.0"
                        % (-limit, limit), 1)


def spins_plan(name, rate=120.0):
    """The motion-envelope issue's plan: the twelve attitudes, then spins of +1, −1, +2, −2
    revolutions of the outer axis from 300°."""
    static_plan(name, dwell_s=0.3, settle_s=0.2)
    lines = ["[[step]]", "angles_deg = {outer = 300.0, inner = 0.0}"]
    for sign, revs in ((1, 1), (-1, 1), (1, 2), (-1, 2)):
        lines += ["[[step]]", "angles_deg = {inner = 0.0}", "rate_dps = {outer = %g}" % (sign * rate),
                  "revolutions = %d" % revs]
    with open(os.path.join(TMP, "plans", name + ".toml"), "a", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return name


def case_envelope():
    # A brisk drive (400 °/s², the config says 300: planned with margin) keeps the test short.
    text = limited_outer(sim_text()).replace("max_accel_dps2 = 100.0", "max_accel_dps2 = 300.0", 1)
    sim_line = "max_accel_dps2 = 120.0      # the trapezoid"
    assert sim_line in text, "config/sim.toml changed"
    text = text.replace(sim_line, "max_accel_dps2 = 400.0      # the trapezoid", 1)
    with Sim(text) as sim:
        with Standd(sim.standd_config()) as st:
            sid = create(st, spins_plan("spins", rate=180.0))
            s = st.wait_end(sid, 180)
            assert s["state"] == "done", s
            st.terminate()
        ext = sim.travelled()
        print("  the outer axis travelled %.1f..%.1f° (limits ±720°)" % ext["outer"])
        assert -720.0 <= ext["outer"][0] and ext["outer"][1] <= 720.0, ext
        assert ext["outer"][1] - ext["outer"][0] > 1000.0, ext


def case_power_cycle():
    """SIGUSR1: sim_stand loses power for 2 s (its Modbus server and IMU pty go and come back,
    at the same port and device link): standd recovers by itself, the next session is done."""
    text = sim_text().replace('device = "/tmp/calstand-sim/imu-slcan"', 'device = "%s/imu-slcan"' % TMP, 1)
    with Sim(text, links=True) as sim:
        with Standd(sim.standd_config()) as st:
            sim.proc.send_signal(signal.SIGUSR1)
            deadline, off = time.monotonic() + 10, None
            while time.monotonic() < deadline and off is None:
                code, h = st.api("GET", "/v1/health")
                if code == 503:
                    off = h
                time.sleep(0.1)
            assert off is not None, "standd never noticed the power cut"
            print("  power off: %s" % off["problems"])
            t0 = time.monotonic()
            while time.monotonic() < t0 + 30:
                code, h = st.api("GET", "/v1/health")
                if code == 200:
                    break
                time.sleep(0.2)
            assert code == 200, h
            _, stand = st.api("GET", "/v1/stand")
            print("  back by itself %.1f s after the power came back; imu link %s" % (
                time.monotonic() - t0, stand["imu"]["link"]))
            assert stand["imu"]["link"]["reopens"] >= 1, stand
            sid = create(st, static_plan("static12", dwell_s=0.3, settle_s=0.2))
            s = st.wait_end(sid)
            assert s["state"] == "done", s
            st.terminate()


def case_backlog_probe():
    """3 s of frames that nobody read wait in the adapter (beyond tcflush's reach) and arrive
    in a burst after the probe opens the line: the probe's rate is the true one within 5 %."""
    with Sim(sim_text({"backlog_s": "3.0"})) as sim:
        time.sleep(3.5)
        r = subprocess.run([ARGS.standd, "--config", sim.standd_config(), "--probe"],
                           capture_output=True, text=True, timeout=30)
        assert r.returncode == 0, r
        imu = json.loads(r.stdout)["imu"]
        print("  probe after a 3 s backlog: %.1f Hz (true 1000 Hz); %d samples in %.0f s" % (
            imu["rate_hz"], imu["samples"], imu["listen_s"]))
        assert imu["samples"] > (imu["listen_s"] + 1.5) * 1000, imu  # the burst came
        assert abs(imu["rate_hz"] - 1000.0) <= 50.0, imu


def case_heartbeat_on_command():
    text = sim_text()  # the heartbeat on the inner axis's command register
    text = re.sub(r"^register = 100$", "register = 14", text, count=1, flags=re.M)
    path = write(os.path.join(TMP, "bad.toml"), text)
    r = subprocess.run([ARGS.standd, "--config", path], capture_output=True, text=True, timeout=10)
    print("  " + r.stderr.strip())
    assert r.returncode == 1, r
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l == "register = 14")
    assert re.search(r"%s:%d: table.heartbeat.register: holding register 14 of table.heartbeat is also "
                     r"table.axis.command of axis \"inner\"" % (re.escape(path), line), r.stderr), r.stderr


def case_faults_12_steps():
    """3 % Modbus timeouts and every connection dropped every 4 s: the heartbeat keeps the
    drives' watchdog fed and a 12-step session completes."""
    overrides = {"modbus_timeout_percent": "3.0", "drop_connection_every_s": "4.0"}
    with Sim(sim_text(overrides)) as sim:
        with Standd(sim.standd_config()) as st:
            sid = create(st, static_plan("static12", dwell_s=0.5, settle_s=0.3))
            s = st.wait_end(sid)
            assert s["state"] == "done", s
            st.terminate()
        sim.stop()
        with open(sim.stderr_path, encoding="utf-8", errors="replace") as f:
            report = f.read()
        m = re.search(r"(\d+) requests, \d+ replies, (\d+) swallowed.*?(\d+) dropped", report)
        print("  done; sim_stand: %s requests, %s swallowed, %s connections dropped" % m.groups())
        assert int(m.group(2)) > 0 and int(m.group(3)) > 0, report


def case_sigterm_stops_table():
    with Sim(sim_text()) as sim:
        config = sim.standd_config()
        with Standd(config) as st:
            sid = create(st, static_plan("static12"))
            st.wait(sid, lambda s: s["step"] >= 1 and s["state"] == "moving", 120, "a move")
            rc, dt = st.terminate(timeout_s=6)
            print("  exit %d after %.2f s" % (rc, dt))
            assert rc == 0 and dt < 5.0, (rc, dt)
        table_commands_are_stop(sim)
        with Standd(config) as st:
            s = st.session(sid)
            assert s["state"] == "interrupted" and s["step"] == positions_rows(sid), s
            st.terminate()


def fault_case(overrides, expect, error_part=None, move_timeout=None):
    if move_timeout:
        overrides = dict(overrides, move_timeout_s=move_timeout)
    with Sim(sim_text(overrides)) as sim:
        with Standd(sim.standd_config()) as st:
            sid = create(st, static_plan("faulty", dwell_s=0.5))
            s = st.wait_end(sid)
            assert s["state"] in expect, s
            if error_part and s["state"] == "failed":
                assert error_part in s["error"], s
            assert s["step"] == positions_rows(sid), (s, positions_rows(sid))
            if s["state"] == "failed":
                rec = json.load(open(os.path.join(TMP, "state", "sessions", sid, "record.json")))
                assert rec["outcome"] == "error", rec
            st.terminate()
        if s["state"] == "failed" and "link" not in (error_part or ""):
            table_commands_are_stop(sim)
        print("  -> %s after %d steps: %s" % (s["state"], s["step"], s.get("error", "")))


def case_fault_axis():
    fault_case({"fault_axis": '"outer"', "fault_on_move": "3"}, ["failed"], "fault bit")


def case_fault_never_in_position():
    fault_case({"never_in_position_axis": '"inner"'}, ["failed"], "move_timeout_s",
               move_timeout="4.0")


def case_fault_modbus_timeout():
    fault_case({"modbus_timeout_percent": "3.0"}, ["done", "failed"], None)


def case_fault_modbus_exception():
    fault_case({"modbus_exception_percent": "3.0"}, ["done", "failed"], None)


def case_fault_drop_connection():
    fault_case({"drop_connection_after_requests": "400"}, ["done", "failed"], "link")


def case_fault_can_loss():
    fault_case({"can_loss_percent": "5.0"}, ["done"], None)


def case_fault_can_corrupt():
    fault_case({"can_corrupt_percent": "5.0"}, ["done"], None)


def case_fault_imu_stall():
    fault_case({"imu_stall_after_s": "12.0", "imu_stall_for_s": "30.0"}, ["failed"], "IMU stalled")


def case_notify_watchdog():
    path = os.path.join(TMP, "notify.sock")
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    listener.bind(path)
    listener.settimeout(0.2)
    with Sim(sim_text()) as sim:
        env = {"NOTIFY_SOCKET": path, "WATCHDOG_USEC": "400000"}
        with Standd(sim.standd_config(), env) as st:
            seen = []
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline:
                try:
                    seen.append(listener.recv(4096).decode())
                except socket.timeout:
                    pass
            text = "\n".join(seen)
            assert "READY=1" in text, text
            pings = text.count("WATCHDOG=1")
            # 5 s at one ping per 200 ms (half of WATCHDOG_USEC): about 25; at least 10.
            assert pings >= 10, (pings, text)
            rc, _ = st.terminate()
            assert rc == 0
            try:
                rest = listener.recv(4096).decode()
            except socket.timeout:
                rest = ""
            print("  READY seen, %d watchdog pings in 5 s; then %r" % (pings, rest[:40]))


def case_bad_config():
    text = sim_text().replace("poll_interval_ms = 50", "poll_intervall_ms = 50")
    path = write(os.path.join(TMP, "bad.toml"), text)
    r = subprocess.run([ARGS.standd, "--config", path], capture_output=True, text=True, timeout=10)
    assert r.returncode == 1, r
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("poll_intervall_ms"))
    assert re.search(r"%s:%d: .*poll_intervall_ms" % (re.escape(path), line), r.stderr), r.stderr


def case_probe():
    with Sim(sim_text()) as sim:
        r = subprocess.run([ARGS.standd, "--config", sim.standd_config(), "--probe"],
                           capture_output=True, text=True, timeout=30)
        assert r.returncode == 0, r
        doc = json.loads(r.stdout)
        assert set(doc["table"]["axes"]) == {"outer", "inner"}, doc
        assert doc["imu"]["rate_hz"] > 500, doc
        g = sum(v * v for v in doc["imu"]["sample"]["acc"]) ** 0.5
        # |f| = g (9.81) through the IMU's few-% scale errors and 0.1 m/s² biases.
        assert 9.4 < g < 10.3, doc


def main():
    global ARGS, TMP
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--sim", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("case")
    ARGS = p.parse_args()
    if os.environ.get("E2E_KEEP"):  # keep the configs and logs for a look afterwards
        TMP = tempfile.mkdtemp(prefix="standd-e2e-")
        print("keeping", TMP)
        os.makedirs(os.path.join(TMP, "plans"))
        globals()["case_" + ARGS.case]()
    else:
        with tempfile.TemporaryDirectory(prefix="standd-e2e-") as tmp:
            TMP = tmp
            os.makedirs(os.path.join(TMP, "plans"))
            globals()["case_" + ARGS.case]()
    print("ok", ARGS.case)


if __name__ == "__main__":
    main()
