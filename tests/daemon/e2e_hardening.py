#!/usr/bin/python3
"""End-to-end tests of what a careless client, a full disk or a damaged file can do to the
real standd (issue 11), against the real sim_stand, over the Unix socket and over TCP.

    e2e_hardening.py --standd BUILD/daemon/standd --sim BUILD/sim_stand/sim_stand \
                     --standctl BUILD/tools/standctl/standctl --source SRC CASE

Cases (each well under a minute): idle_connections, unauth_log, bad_input, umask000,
full_tmpfs, damaged_records, token_whitespace, config_read_once. Exit 0 = pass, 77 = skipped
(a tmpfs cannot be mounted here), anything else = a failed check, with the reason.
The configs come from config/sim.toml as in e2e_standd.py (whose helpers this reuses); the
simulated table is made fast (720 °/s, 3000 °/s²) so that whole sessions take seconds.
"""

import argparse
import ctypes
import ctypes.util
import hashlib
import http.client
import json
import os
import re
import signal
import socket
import sqlite3
import stat
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import e2e_standd as base  # noqa: E402  (Sim, sim_text, static_plan, write)

ARGS = None
TMP = None
SKIP = 77

# ---------------------------------------------------------------- configs and processes


def fast_sim_text(extra_daemon=""):
    """sim.toml with a fast table (both axes) and extra [daemon] lines."""
    text = base.sim_text()
    text = re.sub(r"^max_rate_dps = 200\.0", "max_rate_dps = 720.0", text, flags=re.M)
    text = text.replace("max_accel_dps2 = 120.0", "max_accel_dps2 = 3000.0")
    if extra_daemon:
        text = text.replace("[daemon]\n", "[daemon]\n" + extra_daemon + "\n", 1)
    return text


def quick_plan(name, steps=12):
    """base.static_plan's attitudes in an order with short moves; 0.3 s dwell."""
    attitudes = [(0, 30), (0, 150), (0, -90), (90, -90), (90, 150), (90, 30),
                 (180, 30), (180, 150), (180, -90), (-90, -90), (-90, 150), (-90, 30)]
    lines = ['name = "%s"' % name, "settle_s = 0.2", "dwell_s = 0.3", 'calibrate = ["accelerometer"]']
    for outer, inner in attitudes[:steps]:
        lines += ["[[step]]", "angles_deg = {outer = %g, inner = %g}" % (outer, inner)]
    base.write(os.path.join(TMP, "plans", name + ".toml"), "\n".join(lines) + "\n")
    return name


class Standd:
    """The real standd on the Unix socket or on TCP (port chosen by the kernel, read from the
    log). api() speaks HTTP/1.1 with http.client: no shell, no curl quoting."""

    def __init__(self, config, tcp_token=None, umask=None, wait_up=True):
        self.log_path = os.path.join(TMP, "standd.log")
        self.log = open(self.log_path, "ab")
        self.start_offset = self.log.tell()
        pre = (lambda: os.umask(umask)) if umask is not None else None
        self.proc = subprocess.Popen([ARGS.standd, "--config", config], stdout=self.log,
                                     stderr=subprocess.STDOUT, preexec_fn=pre)
        self.token = tcp_token
        self.sock = os.path.join(TMP, "api.sock")
        self.port = None
        if wait_up:
            try:
                self.wait_up()
            except BaseException:
                self.__exit__()  # never leave a standd behind (a blocked one holds its pipe)
                raise

    def wait_up(self, timeout_s=20):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, "standd exited: %s" % self.log_text()
            if self.token is not None and self.port is None:
                m = re.search(r"API listening on tcp:[0-9.]+:(\d+)", self.log_text(whole=True))
                if m:
                    self.port = int(m.group(1))
            if self.token is not None and self.port is None or \
                    self.token is None and not os.path.exists(self.sock):
                time.sleep(0.1)
                continue
            try:
                status, body = self.api("GET", "/v1/health")
                if status == 200 and body.get("table_connected") and body.get("imu_streaming"):
                    return
            except OSError:
                pass
            time.sleep(0.2)
        raise AssertionError("standd not up within %d s: %s" % (timeout_s, self.log_text()))

    def log_text(self, whole=False):
        """This standd's log (the file is shared by the runs of a case); `whole` or its tail."""
        with open(self.log_path, "rb") as f:
            f.seek(self.start_offset)
            text = f.read().decode(errors="replace")
        return text if whole else text[-3000:]

    def connect(self):
        if self.token is not None:
            return socket.create_connection(("127.0.0.1", self.port), timeout=10)
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.settimeout(10)
        s.connect(self.sock)
        return s

    def api(self, method, path, body=None, raw_body=None, token=True, timeout=10):
        conn = http.client.HTTPConnection("localhost", timeout=timeout)
        conn.sock = self.connect()
        headers = {}
        if token and self.token is not None:
            headers["Authorization"] = "Bearer " + self.token
        data = raw_body if raw_body is not None else (json.dumps(body) if body is not None else None)
        if data is not None:
            headers["Content-Type"] = "application/json"
        conn.request(method, path, body=data, headers=headers)
        r = conn.getresponse()
        text = r.read().decode(errors="replace")
        conn.close()
        try:
            doc = json.loads(text) if text.strip() else None
        except json.JSONDecodeError:
            doc = text
        return r.status, doc

    def session(self, sid):
        status, body = self.api("GET", "/v1/sessions/" + sid)
        assert status == 200, (status, body)
        return body

    def wait(self, sid, pred, timeout_s, what):
        deadline = time.monotonic() + timeout_s
        last = None
        while time.monotonic() < deadline:
            last = self.session(sid)
            if pred(last):
                return last
            time.sleep(0.2)
        raise AssertionError("timeout waiting for %s: %s\n%s" % (what, last, self.log_text()))

    def wait_end(self, sid, timeout_s=60):
        return self.wait(sid, lambda s: s["state"] in ("done", "failed", "aborted", "interrupted"),
                         timeout_s, "the end of the session")

    def create(self, plan, status=201, **extra):
        code, body = self.api("POST", "/v1/sessions", {"plan": plan, **extra})
        assert code == status, (code, body)
        return body.get("id") if isinstance(body, dict) else None

    def terminate(self):
        self.proc.send_signal(signal.SIGTERM)
        rc = self.proc.wait(timeout=10)
        assert rc == 0, (rc, self.log_text())

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def tcp_config(sim, token_text, mode=0o640):
    token_file = os.path.join(TMP, "token")
    with open(token_file, "w") as f:
        f.write(token_text)
    os.chmod(token_file, mode)
    text = open(sim.standd_config()).read()
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))  # a free port (the config takes 1..65535)
    port = probe.getsockname()[1]
    probe.close()
    text = text.replace('api = "unix:%s/api.sock"' % TMP, 'api = "tcp:127.0.0.1:%d"' % port)
    text = text.replace('token_file = "/etc/standd/token"', 'token_file = "%s"' % token_file)
    return base.write(os.path.join(TMP, "standd-tcp.toml"), text), token_file


def sessions_dir():
    return os.path.join(TMP, "state", "sessions")


def tmp_files(root):
    return [os.path.join(d, f) for d, _, fs in os.walk(root) for f in fs if f.endswith(".tmp")]


# ---------------------------------------------------------------- cases


def hold_idle_and_probe(st, n=80):
    """One client holds n idle connections; a new client's /v1/health within 3 s."""
    held = [st.connect() for _ in range(n)]
    time.sleep(0.3)
    t0 = time.monotonic()
    status, body = st.api("GET", "/v1/health", token=False, timeout=3)
    dt = time.monotonic() - t0
    assert status == 200 and body["status"] == "ok", (status, body)
    assert dt < 3.0, dt
    evicted = 0
    for s in held:
        s.setblocking(False)
        try:
            if s.recv(64).startswith(b"HTTP/1.1 408"):
                evicted += 1
        except BlockingIOError:
            pass
        s.close()
    print("  %d idle connections held, health answered in %.3f s, %d idle ones closed with 408"
          % (n, dt, evicted), flush=True)
    assert evicted >= n - 64, evicted  # at most a peer's share (64) stays held


def case_idle_connections():
    with base.Sim(fast_sim_text()) as sim:
        with Standd(sim.standd_config()) as st:
            hold_idle_and_probe(st)
            st.terminate()
        config, _ = tcp_config(sim, "tcp-token\n")
        with Standd(config, tcp_token="tcp-token") as st:
            hold_idle_and_probe(st)
            st.terminate()


def case_unauth_log():
    with base.Sim(fast_sim_text()) as sim:
        config, _ = tcp_config(sim, "right-token\n")
        with Standd(config, tcp_token="right-token") as st:
            before = os.path.getsize(st.log_path)
            refused = 0
            # 2,700 pipelined on 27 keep-alive connections, 300 on connections of their own.
            for _ in range(27):
                s = st.connect()
                s.sendall(b"GET /v1/stand HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer wrong\r\n\r\n" * 99 +
                          b"GET /v1/stand HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
                data = b""
                while True:
                    chunk = s.recv(65536)
                    if not chunk:
                        break
                    data += chunk
                s.close()
                refused += data.count(b"HTTP/1.1 401")
            for _ in range(300):
                status, _ = st.api("GET", "/v1/sessions", token=False)
                refused += status == 401
            assert refused == 3000, refused
            time.sleep(0.5)
            grown = os.path.getsize(st.log_path) - before
            print("  3000 unauthenticated requests: 401 each, log grew by %d bytes" % grown, flush=True)
            assert grown < 100_000, (grown, st.log_text())
            status, _ = st.api("GET", "/v1/stand")
            assert status == 200
            st.terminate()


def case_bad_input():
    with base.Sim(fast_sim_text()) as sim:
        with Standd(sim.standd_config()) as st:
            plan = quick_plan("q")
            expect = [
                ({"plan": plan, "dut": "x" * 257}, 400, "dut"),
                ({"plan": plan, "dut": "D" * (1024 * 1024 - 100)}, 400, "dut"),
                ({"plan": plan, "label": "L" * 5000}, 400, "label"),
                ({"plan": plan, "label": "\x1b[2J\x1b]0;owned\x07"}, 400, "label"),
            ]
            for body, status, word in expect:
                code, reply = st.api("POST", "/v1/sessions", body)
                assert code == status and word in reply["error"], (code, reply)
            code, reply = st.api("POST", "/v1/sessions", raw_body='{"plan": "nope", "plan": "%s"}' % plan)
            assert code == 400 and "appears twice" in reply["error"], (code, reply)
            # The absurd plans of the issue: each number bounded, refused at its key.
            text = open(os.path.join(TMP, "plans", plan + ".toml")).read()
            absurd = {
                "settle_s": text.replace("settle_s = 0.2", "settle_s = 1e300"),
                "dwell_s": text.replace("dwell_s = 0.3", "dwell_s = 1e12"),
                "least rate": text + "[[step]]\nangles_deg = {inner = 0.0}\nrate_dps = {outer = 1e-300}\n"
                                     "revolutions = 1\n",
            }
            for word, plan_text in absurd.items():
                base.write(os.path.join(TMP, "plans", "absurd.toml"), plan_text)
                code, reply = st.api("POST", "/v1/sessions", {"plan": "absurd"})
                assert code == 422 and word in reply["error"], (word, code, reply)
            # 108,000 steps (a 4 MB file), 10,001 steps in under 1 MiB, and 50 MB.
            steps = "".join("[[step]]\nangles_deg={outer=0,inner=30}\n" for _ in range(108000))
            base.write(os.path.join(TMP, "plans", "huge.toml"), 'name = "huge"\n' + steps)
            code, reply = st.api("POST", "/v1/sessions", {"plan": "huge"})
            assert code == 422 and "1 MiB" in reply["error"], (code, reply)
            steps = "".join("[[step]]\nangles_deg={outer=0,inner=30}\n" for _ in range(10001))
            base.write(os.path.join(TMP, "plans", "many.toml"), 'name = "many"\n' + steps)
            code, reply = st.api("POST", "/v1/sessions", {"plan": "many"})
            assert code == 422 and "10001 steps" in reply["error"], (code, reply)
            with open(os.path.join(TMP, "plans", "fifty.toml"), "wb") as f:
                f.write(b'name = "fifty"\n' + b"#" * (50 * 1024 * 1024) + b"\n")
            t0 = time.monotonic()
            code, reply = st.api("POST", "/v1/sessions", {"plan": "fifty"})
            assert code == 422 and "1 MiB" in reply["error"], (code, reply)
            print("  50 MB plan refused in %.3f s" % (time.monotonic() - t0), flush=True)
            assert not os.listdir(sessions_dir()), os.listdir(sessions_dir())
            status, body = st.api("GET", "/v1/health")
            assert status == 200 and body["status"] == "ok"
            st.terminate()


def case_umask000():
    with base.Sim(fast_sim_text()) as sim:
        with Standd(sim.standd_config(), umask=0o000) as st:
            sid = st.create(quick_plan("q"), dut="SN-umask")
            s = st.wait_end(sid)
            assert s["state"] == "done", s
            st.terminate()
    state = os.path.join(TMP, "state")
    loose = []
    seen = 0
    for d, dirs, files in os.walk(state):
        for name in [""] + dirs + files:
            p = os.path.join(d, name) if name else d
            mode = stat.S_IMODE(os.lstat(p).st_mode)
            seen += 1
            if mode & 0o027:
                loose.append("%s %04o" % (os.path.relpath(p, TMP), mode))
    names = {f for _, _, fs in os.walk(state) for f in fs}
    assert {"standd.db", "record.json", "result.json", "positions.csv", "plan.toml", "000.npy"} <= names, names
    print("  %d entries under state_dir, none group-writable or world-accessible" % seen, flush=True)
    assert not loose, loose


def mount_tmpfs(path, size):
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    os.makedirs(path, exist_ok=True)
    if libc.mount(b"tmpfs", path.encode(), b"tmpfs", 0, ("size=%s,mode=0700" % size).encode()) != 0:
        return libc, os.strerror(ctypes.get_errno())
    return libc, None


def fill(path):
    filler = os.path.join(path, "filler")
    with open(filler, "wb", buffering=0) as f:
        try:
            while True:
                f.write(b"f" * 65536)
                f.flush()
        except OSError:
            pass
    return filler


def case_full_tmpfs():
    state = os.path.join(TMP, "state")
    libc, why = mount_tmpfs(state, "12m")
    if why:
        print("  skipped: cannot mount a tmpfs here (%s)" % why)
        sys.exit(SKIP)
    try:
        with base.Sim(fast_sim_text("min_free_mb = 1")) as sim:
            config = sim.standd_config()
            with Standd(config) as st:
                plan = quick_plan("q")
                sid = st.create(plan)
                st.wait(sid, lambda s: s["step"] >= 1, 30, "a finished step")
                filler = fill(state)
                s = st.wait_end(sid)
                assert s["state"] == "failed" and "No space left on device" in s["error"], s
                assert tmp_files(state) == [], tmp_files(state)
                status, body = st.api("GET", "/v1/health")
                assert status == 200 and body["status"] == "ok", (status, body)
                code, reply = st.api("POST", "/v1/sessions", {"plan": plan})
                assert code == 507 and "min_free_mb" in reply["error"], (code, reply)
                print("  full: %s; POST -> 507" % s["error"], flush=True)
                os.remove(filler)
                record = os.path.join(state, "sessions", sid, "record.json")
                deadline = time.monotonic() + 10
                while not os.path.exists(record) and time.monotonic() < deadline:
                    time.sleep(0.2)
                assert os.path.exists(record), st.log_text()
                st.terminate()
            with Standd(config) as st:
                s = st.session(sid)
                assert s["state"] == "failed" and "No space left on device" in s["error"], s
                assert json.load(open(record))["outcome"] == "error"
                nxt = st.create(plan)
                s = st.wait_end(nxt)
                assert s["state"] == "done", s
                print("  after the restart: still failed; a new session -> done", flush=True)
                st.terminate()
    finally:
        libc.umount2(state.encode(), 2)  # MNT_DETACH


def seed_damaged(state):
    """Two sessions whose record.json is damaged, straight into the index and their dirs."""
    db = sqlite3.connect(os.path.join(state, "standd.db"))
    for sid, st, record in (("20261201T000000Z-00000001", "acquiring", '{"outcome": "error", "reason": 42}'),
                            ("20261201T000000Z-00000002", "done", '{"outcome": "pass", "rea')):
        db.execute("INSERT INTO sessions (id, state, step, steps, plan_name, dut, label, error, created_utc, "
                   "started_utc, ended_utc, summary) VALUES (?, ?, 0, 12, 'q', '', '', '', "
                   "'2026-12-01T00:00:00Z', '', '', '{}')", (sid, st))
        os.makedirs(os.path.join(state, "sessions", sid, "samples"))
        base.write(os.path.join(state, "sessions", sid, "record.json"), record)
    db.commit()
    db.close()


def case_damaged_records():
    with base.Sim(fast_sim_text()) as sim:
        config = sim.standd_config()
        with Standd(config) as st:  # creates the index
            st.terminate()
        seed_damaged(os.path.join(TMP, "state"))
        with Standd(config) as st:
            status, body = st.api("GET", "/v1/sessions")
            assert status == 200, (status, body)
            damaged = {s["id"]: s.get("damaged") for s in body["sessions"]}
            assert len(damaged) == 2 and all(damaged.values()), damaged
            print("  standd serves; listed as damaged: %s" % damaged, flush=True)
            st.terminate()


def case_token_whitespace():
    with base.Sim(fast_sim_text()) as sim:
        config, token_file = tcp_config(sim, "\t  the-token \t\r\n\n")
        with Standd(config, tcp_token="the-token") as st:
            status, body = st.api("GET", "/v1/stand")
            assert status == 200, (status, body)
            r = subprocess.run([ARGS.standctl, "--api", "tcp:127.0.0.1:%d" % st.port, "--token-file",
                                token_file, "status"], capture_output=True, text=True, timeout=30)
            assert r.returncode == 0 and r.stderr == "", r
            st.terminate()
        # Readable by others: standd refuses to start, naming the file and its mode.
        os.chmod(token_file, 0o644)
        r = subprocess.run([ARGS.standd, "--config", config], capture_output=True, text=True, timeout=20)
        assert r.returncode == 1 and "has mode 0644" in r.stderr and token_file in r.stderr, r
        print("  token with blanks and tabs: standd and standctl agree; 0644 refused: %s"
              % r.stderr.strip(), flush=True)


def case_config_read_once():
    with base.Sim(fast_sim_text()) as sim:
        text = open(sim.standd_config(), "rb").read()
        fifo = os.path.join(TMP, "standd.fifo")
        os.mkfifo(fifo)

        def feed():
            with open(fifo, "wb") as f:  # blocks until standd opens it; one reader, one read
                f.write(text)

        writer = threading.Thread(target=feed, daemon=True)
        writer.start()
        with Standd(fifo) as st:  # a pipe can be read once: a second read would never return
            sid = st.create(quick_plan("q"))
            st.api("POST", "/v1/sessions/%s/abort" % sid)
            st.wait_end(sid)
            record = json.load(open(os.path.join(sessions_dir(), sid, "record.json")))
            assert record["config_sha256"] == hashlib.sha256(text).hexdigest(), record
            print("  config from a pipe; record's config_sha256 is of the bytes parsed", flush=True)
            st.terminate()


def main():
    global ARGS, TMP
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--sim", required=True)
    p.add_argument("--standctl", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("case")
    ARGS = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="standd-hardening-") as tmp:
        TMP = tmp
        base.ARGS, base.TMP = ARGS, TMP
        os.makedirs(os.path.join(TMP, "plans"))
        t0 = time.monotonic()
        globals()["case_" + ARGS.case]()
        print("ok %s (%.1f s)" % (ARGS.case, time.monotonic() - t0))


if __name__ == "__main__":
    main()
