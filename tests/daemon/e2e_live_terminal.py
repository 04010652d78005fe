#!/usr/bin/python3
"""The live terminal of standctl against the real standd and sim_stand (issue 12):

    e2e_live_terminal.py --standd B --sim B --standctl B --source SRC

`standctl calibrate --plan live-prompt --wait` runs in a pseudo-terminal. Its prompt step must
be on the terminal within 3 s of the session entering `waiting`; Enter is written 75 s later
(longer than any read timeout standctl once had), and standctl must still be waiting, confirm,
and exit 0 at `done`. Meanwhile a second, raw client on the event stream must never see 30 s of
silence (the 15 s keepalive comment) and must see an id on every event; a third connection with
Last-Event-ID must get exactly the events after that id. Then `standctl watch ID` on the
finished session prints how it ended and exits 0, and SIGINT to a `watch` of a running session
says that the session goes on, how to watch or abort it, and exits 130.
Reuses the Sim and Standd harness of e2e_standd.py. Exit status 0 = pass.
"""

import argparse
import os
import pty
import re
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time

import e2e_standd as E

PLAN = "live-prompt"


class PtyProcess:
    """A child on a pseudo-terminal (stdin, stdout and stderr), its output timestamped."""

    def __init__(self, argv, env):
        self.pid, self.fd = pty.fork()
        if self.pid == 0:
            os.execve(argv[0], argv, env)
        self.chunks = []  # (monotonic time, bytes)
        self.lock = threading.Lock()
        self.status = None
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        while True:
            try:
                data = os.read(self.fd, 4096)
            except OSError:
                return
            if not data:
                return
            with self.lock:
                self.chunks.append((time.monotonic(), data))

    def text(self):
        with self.lock:
            return b"".join(c for _, c in self.chunks).decode(errors="replace")

    def first_time(self, needle):
        """When `needle` was first complete in the output (None: not yet)."""
        with self.lock:
            acc = b""
            for t, c in self.chunks:
                acc += c
                if needle.encode() in acc:
                    return t
        return None

    def wait_for(self, pattern, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            m = re.search(pattern, self.text())
            if m:
                return m
            assert self.alive(), "exited early: %s" % self.text()
            time.sleep(0.05)
        raise AssertionError("no %r within %s s in:\n%s" % (pattern, timeout_s, self.text()))

    def alive(self):
        if self.status is not None:
            return False
        pid, status = os.waitpid(self.pid, os.WNOHANG)
        if pid == 0:
            return True
        self.status = status
        return False

    def wait(self, timeout_s):
        deadline = time.monotonic() + timeout_s
        while self.alive():
            assert time.monotonic() < deadline, "still running after %s s:\n%s" % (
                timeout_s, self.text())
            time.sleep(0.1)
        self.thread.join(timeout=2)
        return os.waitstatus_to_exitcode(self.status)


class RawStream:
    """GET …/events over the Unix socket with no client library: every recv timestamped."""

    def __init__(self, sock_path, sid, last_event_id=None):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.connect(sock_path)
        extra = "Last-Event-ID: %s\r\n" % last_event_id if last_event_id is not None else ""
        self.sock.sendall(("GET /v1/sessions/%s/events HTTP/1.1\r\nHost: x\r\n%s\r\n" %
                           (sid, extra)).encode())
        self.started = time.monotonic()
        self.recvs = []  # (time, bytes)
        self.closed_at = None
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        while True:
            data = self.sock.recv(65536)
            if not data:
                self.closed_at = time.monotonic()
                return
            self.recvs.append((time.monotonic(), data))

    def body(self):
        raw = b"".join(d for _, d in self.recvs).decode(errors="replace")
        return raw.partition("\r\n\r\n")[2]

    def events(self):
        """[(id or None, event, data)] of the complete events received."""
        out = []
        for block in self.body().split("\n\n")[:-1]:
            fields = {}
            for line in block.split("\n"):
                if line.startswith(":") or not line:
                    continue
                name, _, value = line.partition(": ")
                fields[name] = value
            if "data" in fields:
                out.append((fields.get("id"), fields.get("event"), fields["data"]))
        return out

    def time_of(self, needle):
        acc = b""
        for t, d in self.recvs:
            acc += d
            if needle.encode() in acc:
                return t
        return None

    def longest_silence_s(self, until):
        times = [self.started] + [t for t, _ in self.recvs] + [until]
        return max(b - a for a, b in zip(times, times[1:]))


def check_ids(events, what):
    ids = [e[0] for e in events]
    assert all(i is not None and i.isdigit() for i in ids), "%s: an event without id: %s" % (
        what, events)
    nums = [int(i) for i in ids]
    # The first event (the state now) carries the id of the last logged event; the live ones
    # after it count up by one.
    assert nums[1:] == list(range(nums[0] + 1, nums[0] + len(nums))), "%s ids %s" % (what, nums)
    return nums


def calibrate_in_pty(d, env):
    proc = PtyProcess([E.ARGS.standctl, "calibrate", "--plan", PLAN, "--wait"], env)
    sid = proc.wait_for(r"session (\S+) queued", 15).group(1)
    raw = RawStream(d.sock, sid)
    d.wait(sid, lambda s: s["state"] == "waiting", 120, "the prompt step")
    t_waiting = None
    deadline = time.monotonic() + 5
    while t_waiting is None and time.monotonic() < deadline:
        t_waiting = raw.time_of('"state":"waiting"')
        time.sleep(0.05)
    assert t_waiting is not None, "the raw stream did not see waiting: %s" % raw.body()
    proc.wait_for(r"press Enter to confirm", 5)
    t_prompt = proc.first_time("press Enter to confirm")
    print("prompt on the terminal %.2f s after the raw stream saw waiting" % (t_prompt - t_waiting))
    assert t_prompt - t_waiting <= 3.0, proc.text()
    assert "Check the IMU cable, then confirm" in proc.text()
    assert "standctl confirm %s" % sid in proc.text()

    time.sleep(max(0.0, t_waiting + 75 - time.monotonic()))
    assert proc.alive(), "standctl gave up while the session waited:\n" + proc.text()
    assert d.session(sid)["state"] == "waiting"
    os.write(proc.fd, b"\n")
    code = proc.wait(240)
    out = proc.text()
    assert code == 0, "standctl exited %s:\n%s\n%s" % (code, out, d.log_text())
    assert "confirmed" in out, out
    assert re.search(r"session %s done \(pass\)" % re.escape(sid), out), out
    assert "timed out" not in out and "reconnecting" not in out, out

    raw.thread.join(timeout=10)
    end = raw.closed_at or time.monotonic()
    silence = raw.longest_silence_s(end)
    print("raw client: longest silence %.1f s" % silence)
    assert silence < 30.0, "the event stream was silent for %.1f s" % silence
    assert raw.body().count(": keepalive") >= 4, raw.body()
    events = raw.events()
    nums = check_ids(events, "raw stream")
    assert events[-1][1] == "end", events[-1]
    return sid, nums


def replay_after(d, sid, nums):
    """Last-Event-ID: the events after it, the same ids, up to the end."""
    after = nums[len(nums) // 2]
    raw = RawStream(d.sock, sid, last_event_id=after)
    raw.thread.join(timeout=10)
    events = raw.events()
    got = [int(e[0]) for e in events]
    assert got == [n for n in nums if n > after], (after, got, nums)
    assert events[-1][1] == "end"


def watch_finished(env, sid):
    import subprocess
    r = subprocess.run([E.ARGS.standctl, "watch", sid], env=env, capture_output=True, text=True,
                       timeout=20)
    assert r.returncode == 0, (r.returncode, r.stdout, r.stderr)
    assert ("session %s done (pass)" % sid) in r.stdout, r.stdout


def sigint_detaches(d, env):
    status, body = d.api("POST", "/v1/sessions", {"plan": PLAN})
    assert status == 201, (status, body)
    sid = body["id"]
    proc = PtyProcess([E.ARGS.standctl, "watch", sid], env)
    proc.wait_for(r"operator: Check the IMU cable", 120)
    os.kill(proc.pid, signal.SIGINT)
    code = proc.wait(10)
    out = proc.text()
    assert code == 130, (code, out)
    assert "session %s goes on" % sid in out, out
    assert "standctl watch %s" % sid in out and "standctl abort %s" % sid in out, out
    assert d.session(sid)["state"] == "waiting", "the session did not go on"
    status, _ = d.api("POST", "/v1/sessions/%s/abort" % sid)
    assert status == 202, status
    assert d.wait_end(sid, 60)["state"] == "aborted"


def main():
    ap = argparse.ArgumentParser()
    for name in ("--standd", "--sim", "--standctl", "--source"):
        ap.add_argument(name, required=True)
    E.ARGS = ap.parse_args()
    E.TMP = tempfile.mkdtemp(prefix="calstand-live-")
    try:
        os.makedirs(os.path.join(E.TMP, "plans"))
        shutil.copy(os.path.join(E.ARGS.source, "tests", "daemon", PLAN + ".toml"),
                    os.path.join(E.TMP, "plans"))
        with E.Sim(E.sim_text()) as sim, E.Standd(sim.standd_config()) as d:
            env = {k: v for k, v in os.environ.items() if k != "STANDD_TOKEN_FILE"}
            env["STANDD_API"] = "unix:" + d.sock
            env["TERM"] = "xterm"
            sid, nums = calibrate_in_pty(d, env)
            replay_after(d, sid, nums)
            watch_finished(env, sid)
            sigint_detaches(d, env)
    finally:
        shutil.rmtree(E.TMP, ignore_errors=True)
    print("PASS")


if __name__ == "__main__":
    sys.exit(main())
