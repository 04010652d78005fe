#!/usr/bin/env python3
"""Runs the shell examples of the docs as written, against sim_stand and standd.

Every ```sh block of each Markdown file is run in order in one shell state (variables a block
sets, such as ID, reach the next block, as they would for a reader typing them), with the
built programs first on PATH, against sim_stand and standd started from config/sim.toml exactly
as shipped: the API on unix:/run/standd/api.sock, sim_stand's links under /tmp/calstand-sim.
So that those fixed paths and ports collide with nothing on the machine, everything runs in a
private mount and network namespace (unshare; root needed, else exit 77 = skipped).

A block may be preceded by a directive comment:
  <!-- doc-test: skip: REASON -->        not run (it installs into the system, needs systemd
                                         as PID 1, …); the reason is required and printed.
  <!-- doc-test: api tcp:HOST:PORT -->   standd is restarted with `[daemon] api` set to that
                                         and a fresh token in /etc/standd/token (mode 0640).
A block fails the test when it exits non-zero (bash -e -o pipefail) or runs over 300 s; the
error names FILE:LINE of the block and shows its output.
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

NS_FLAG = "CALSTAND_DOCTEST_IN_NAMESPACE"
BLOCK_TIMEOUT_S = 300
FENCE = re.compile(r"^```(\S*)\s*$")
DIRECTIVE = re.compile(r"^<!--\s*doc-test:\s*(.*?)\s*-->\s*$")


def parse_blocks(path):
    """[(line, info, directive, text)] of every fenced block tagged sh."""
    blocks, lines = [], open(path, encoding="utf-8").read().split("\n")
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        start, info = i, m.group(1)
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        if j == len(lines):
            raise SystemExit(f"{path}:{start + 1}: code block never closed")
        directive = None
        k = start - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        if k >= 0 and (d := DIRECTIVE.match(lines[k])):
            directive = d.group(1)
        if info == "sh":
            blocks.append((start + 1, info, directive, "\n".join(lines[start + 1:j]) + "\n"))
        i = j + 1
    return blocks


class Stand:
    """sim_stand and standd from the shipped config/sim.toml (standd's api may be changed)."""

    def __init__(self, args, work):
        self.args, self.work = args, work
        self.sim = self.standd = None

    def start_sim(self):
        log = open(os.path.join(self.work, "sim.log"), "wb")
        self.sim = subprocess.Popen([self.args.sim, "--config", self.config_path(None)],
                                    stdout=subprocess.PIPE, stderr=log)
        line = self.sim.stdout.readline()
        if not line:
            raise SystemExit("sim_stand: exited before its ready line (sim.log below)\n" +
                             open(os.path.join(self.work, "sim.log")).read())

    def config_path(self, api):
        shipped = os.path.join(self.args.source, "config", "sim.toml")
        if api is None:
            return shipped
        text = open(shipped, encoding="utf-8").read()
        text, n = re.subn(r'(?m)^api = ".*"$', f'api = "{api}"', text, count=1)
        assert n == 1, "config/sim.toml has no `api =` line"
        path = os.path.join(self.work, "standd-tcp.toml")
        open(path, "w", encoding="utf-8").write(text)
        return path

    def start_standd(self, api=None):
        self.stop_standd()
        log = open(os.path.join(self.work, "standd.log"), "ab")
        self.standd = subprocess.Popen([self.args.standd, "--config", self.config_path(api)],
                                       stdout=log, stderr=log, cwd=self.work)
        self.health_probe = ["curl", "-sf", "-o", "/dev/null"]
        if api is None:
            self.health_probe += ["--unix-socket", "/run/standd/api.sock",
                                  "http://localhost/v1/health"]
        else:
            self.health_probe += [f"http://{api.split(':', 1)[1]}/v1/health"]
        self.wait_ready()

    # /v1/health answers 200 only when the stand can run a session now: after a start, and
    # before each example (the previous one's aborted session may still be stopping the table).
    def wait_ready(self, timeout_s=30):
        deadline = time.monotonic() + timeout_s
        while subprocess.call(self.health_probe) != 0:
            if self.standd.poll() is not None or time.monotonic() > deadline:
                raise SystemExit(f"standd not ready within {timeout_s} s (standd.log below)\n"
                                 + open(os.path.join(self.work, "standd.log")).read())
            time.sleep(0.3)

    def stop_standd(self):
        if self.standd and self.standd.poll() is None:
            self.standd.send_signal(signal.SIGTERM)
            self.standd.wait(timeout=15)
        self.standd = None

    def stop(self):
        self.stop_standd()
        if self.sim and self.sim.poll() is None:
            self.sim.send_signal(signal.SIGTERM)
            self.sim.wait(timeout=10)


def run_block(path, line, text, env_file, work, env):
    block_file = os.path.join(work, "block.sh")
    open(block_file, "w", encoding="utf-8").write(text)
    script = (f'source "{env_file}"; set -a; source "{block_file}"; set +a; '
              f'export -p > "{env_file}"')
    try:
        r = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script], cwd=work, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           timeout=BLOCK_TIMEOUT_S)
        out, code = r.stdout.decode(errors="replace"), r.returncode
    except subprocess.TimeoutExpired as e:
        out, code = (e.stdout or b"").decode(errors="replace"), f"timeout {BLOCK_TIMEOUT_S} s"
    print(f"--- {path}:{line} (exit {code})\n{text}{out}", flush=True)
    if code != 0:
        raise SystemExit(f"FAIL {path}:{line}: the example exited {code}")


def private_dirs(plans_src):
    subprocess.check_call(["mount", "--make-rprivate", "/"])
    subprocess.check_call(["ip", "link", "set", "lo", "up"])
    for d in ("/run", "/etc/standd", "/tmp/calstand-sim"):
        subprocess.check_call(["mount", "-t", "tmpfs", "-o", "mode=0755", "calstand-doctest", d])
    os.makedirs("/run/standd")
    shutil.copytree(plans_src, "/etc/standd/plans",
                    ignore=lambda _d, names: [n for n in names if not n.endswith(".toml")])


def in_namespace(args):
    private_dirs(os.path.join(args.source, "plans"))
    work = tempfile.mkdtemp(prefix="calstand-doctest-")
    env = dict(os.environ)
    env["PATH"] = ":".join(os.path.dirname(p) for p in (
        args.standd, args.standctl, args.standcal, args.sim)) + ":" + env["PATH"]
    env.pop(NS_FLAG, None)
    stand = Stand(args, work)
    ran = skipped = 0
    try:
        stand.start_sim()
        stand.start_standd()
        for path in args.files:
            env_file = os.path.join(work, "env.sh")
            open(env_file, "w").close()
            for line, _info, directive, text in parse_blocks(path):
                if directive and directive.startswith("skip"):
                    reason = directive.partition(":")[2].strip()
                    if not reason:
                        raise SystemExit(f"{path}:{line}: doc-test skip without a reason")
                    print(f"--- {path}:{line} skipped: {reason}")
                    skipped += 1
                    continue
                if directive and directive.startswith("api "):
                    api = directive.split(None, 1)[1]
                    with open("/etc/standd/token", "w") as f:
                        f.write(os.urandom(24).hex() + "\n")
                    os.chmod("/etc/standd/token", 0o640)
                    stand.start_standd(api)
                elif directive:
                    raise SystemExit(f"{path}:{line}: unknown doc-test directive '{directive}'")
                stand.wait_ready()
                run_block(path, line, text, env_file, work, env)
                ran += 1
            if stand.standd is None or stand.standd.args[-1] != stand.config_path(None):
                stand.start_standd()
    finally:
        stand.stop()
    if ran == 0:
        raise SystemExit("no sh block ran: the files have no runnable examples")
    print(f"PASS: {ran} examples ran, {skipped} skipped with their reasons")


def main():
    p = argparse.ArgumentParser()
    for name in ("standd", "standctl", "standcal", "sim", "source"):
        p.add_argument("--" + name, required=True)
    p.add_argument("files", nargs="+")
    args = p.parse_args()
    if os.environ.get(NS_FLAG):
        return in_namespace(args)
    if os.geteuid() != 0:
        print("doc_examples: needs root for a private mount and network namespace; skipped")
        return 77
    for f in args.files:
        parse_blocks(f)  # a malformed file fails before anything starts
    probe = subprocess.run(["unshare", "--mount", "--net", "--fork", "--", "true"],
                           capture_output=True, text=True)
    if probe.returncode != 0:  # a container without CAP_SYS_ADMIN, a kernel without namespaces
        print("doc_examples: cannot make a private mount and network namespace here (%s); "
              "skipped" % probe.stderr.strip())
        return 77
    env = dict(os.environ, **{NS_FLAG: "1"})
    created = not os.path.isdir("/etc/standd")
    os.makedirs("/etc/standd", exist_ok=True)
    os.makedirs("/tmp/calstand-sim", exist_ok=True)
    try:
        return subprocess.call(["unshare", "--mount", "--net", "--fork", "--",
                                sys.executable, os.path.abspath(__file__)] + sys.argv[1:],
                               env=env)
    finally:
        if created:
            os.rmdir("/etc/standd")


if __name__ == "__main__":
    sys.exit(main())
