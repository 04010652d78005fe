#!/usr/bin/python3
"""[daemon] log_format = "json": every line standd writes (standard output and error) is one
JSON object with time, level, logger, thread and message, through a whole session against the
real sim_stand and a SIGTERM, and also when standd fails at startup.

    e2e_json_log.py --standd BUILD/daemon/standd --sim BUILD/sim_stand/sim_stand \
                    --source SRC CASE

Cases: session (the log of a quick session and a clean stop), startup_error (an API socket
in a missing directory: exit 1, the reason as an error-level JSON line), text (the default
stays text: no line parses as JSON, so the check above can tell them apart).
Exit 0 = pass, anything else = a failed check, with the reason.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import e2e_hardening as hard  # noqa: E402  (Standd, fast_sim_text, quick_plan)
import e2e_standd as base  # noqa: E402  (Sim)

ARGS = None
TIME = re.compile(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$")
LEVELS = {"trace", "debug", "info", "warning", "error", "critical"}


def json_lines(text):
    """Each line of `text` as a checked log object; AssertionError names the first bad one."""
    lines = [line for line in text.split("\n") if line != ""]
    assert lines, "standd wrote nothing"
    out = []
    for n, line in enumerate(lines, 1):
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as e:
            raise AssertionError("line %d is not JSON (%s): %r" % (n, e, line))
        assert isinstance(obj, dict), "line %d: not an object: %r" % (n, line)
        assert set(obj) == {"time", "level", "logger", "thread", "message"}, (n, sorted(obj))
        assert TIME.match(obj["time"]), (n, obj["time"])
        assert obj["level"] in LEVELS, (n, obj["level"])
        assert isinstance(obj["thread"], int) and isinstance(obj["message"], str), (n, obj)
        out.append(obj)
    return out


def case_session():
    sim = base.Sim(hard.fast_sim_text('log_format = "json"'))
    try:
        plan = hard.quick_plan("json-log")
        with hard.Standd(sim.standd_config()) as st:
            sid = st.create(plan)
            end = st.wait_end(sid)
            assert end["state"] == "done", end
            st.api("GET", "/v1/sessions/no-such-session")
            st.terminate()
            logs = json_lines(st.log_text(whole=True))
    finally:
        sim.stop()
    messages = [o["message"] for o in logs]
    for wanted in ("standd ready", "signal 15: stopping", "standd stopped"):
        assert any(wanted in m for m in messages), (wanted, messages)
    print("%d JSON lines, levels %s" % (len(logs), sorted({o["level"] for o in logs})))


def case_startup_error():
    text = hard.fast_sim_text('log_format = "json"')
    missing = os.path.join(hard.TMP, "no-such-dir", "api.sock")
    text = text.replace('api = "unix:%s/api.sock"' % hard.TMP, 'api = "unix:%s"' % missing)
    sim = base.Sim(text)
    try:
        r = subprocess.run([ARGS.standd, "--config", sim.standd_config()], capture_output=True,
                           text=True, timeout=30)
    finally:
        sim.stop()
    assert r.returncode == 1, (r.returncode, r.stdout, r.stderr)
    logs = json_lines(r.stdout + r.stderr)
    errors = [o for o in logs if o["level"] == "error"]
    assert any("daemon.api" in o["message"] for o in errors), logs


def case_text():
    sim = base.Sim(hard.fast_sim_text())
    try:
        with hard.Standd(sim.standd_config()) as st:
            st.terminate()
            text = st.log_text(whole=True)
    finally:
        sim.stop()
    lines = [line for line in text.split("\n") if line]
    assert lines and not any(line.startswith("{") for line in lines), lines
    try:
        json_lines(text)
    except AssertionError:
        return
    raise AssertionError("the text log passed the JSON check")


def main():
    global ARGS
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--sim", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("case", choices=["session", "startup_error", "text"])
    ARGS = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="standd-json-") as tmp:
        os.makedirs(os.path.join(tmp, "plans"))
        hard.ARGS, hard.TMP = ARGS, tmp
        base.ARGS, base.TMP = ARGS, tmp
        t0 = time.monotonic()
        globals()["case_" + ARGS.case]()
        print("ok %s (%.1f s)" % (ARGS.case, time.monotonic() - t0))


if __name__ == "__main__":
    main()
