#!/usr/bin/python3
"""standd's per-step overhead against sim_stand (docs/performance.md): the time a step spends
beyond what its plan asks for, from the session's event stream stamped on arrival.

  bench/step_overhead.py --standd B/daemon/standd --sim B/sim_stand/sim_stand --source .

Runs the twelve static attitudes (settle_s 0.5, dwell_s 1.0) and prints the median and the
maximum over the steps of (STEP_OVERHEAD_DUMP=1 also prints every event with its time):
  settle overhead  = (settling -> acquiring) - settle_s: the encoders' and IMU's stillness
                     checks after the plan's settle time;
  step-end overhead = (acquiring -> next moving) - dwell_s: the step's means, the live
                     estimate, positions.csv written and synced, the next move commanded.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "tests", "daemon"))
import e2e_standd as e2e  # noqa: E402  the e2e harness: Sim, Standd, static_plan

SETTLE_S, DWELL_S = 0.5, 1.0


def follow(st, sid):
    """(monotonic time, state, step) of every event until the session ends."""
    proc = subprocess.Popen(["curl", "-s", "-N", "--unix-socket", st.sock,
                             "http://localhost/v1/sessions/%s/events" % sid],
                            stdout=subprocess.PIPE, text=True)
    out = []
    for line in proc.stdout:
        t = time.monotonic()
        if not line.startswith("data: "):
            continue
        doc = json.loads(line[6:])
        if "state" in doc:
            out.append((t, doc["state"], doc.get("step")))
            if doc["state"] in ("done", "failed", "aborted", "interrupted"):
                break
    proc.kill()
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--sim", required=True)
    p.add_argument("--source", required=True)
    e2e.ARGS = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="step-overhead-") as tmp:
        e2e.TMP = tmp
        os.makedirs(os.path.join(tmp, "plans"))
        with e2e.Sim(e2e.sim_text()) as sim, e2e.Standd(sim.standd_config()) as st:
            sid = e2e.create(st, e2e.static_plan("static12", dwell_s=DWELL_S, settle_s=SETTLE_S))
            events = follow(st, sid)
    assert events and events[-1][1] == "done", events[-3:]
    if os.environ.get("STEP_OVERHEAD_DUMP"):
        for t, state, step in events:
            print("%8.3f %-10s %s" % (t - events[0][0], state, step))
    # A step's "acquiring" events: the first when it starts, then one with the step count
    # advanced when it is taken (still acquiring until the next move). So: the first
    # acquiring after the step's settling, and the next step's first moving.
    def first(state, step, after=-1.0):
        return next((t for t, st_, sp in events if st_ == state and sp == step and t > after),
                    None)

    settle, end = [], []
    for s in sorted({sp for _, _, sp in events if sp is not None}):
        t_settling = first("settling", s)
        t_acquiring = first("acquiring", s, t_settling) if t_settling is not None else None
        if t_acquiring is None:
            continue
        settle.append(t_acquiring - t_settling - SETTLE_S)
        t_next = first("moving", s + 1, t_acquiring)
        if t_next is not None:
            end.append(t_next - t_acquiring - DWELL_S)
    for name, xs in (("settle overhead", settle), ("step-end overhead", end)):
        print("%-18s %2d steps: median %5.1f ms, max %5.1f ms" % (
            name, len(xs), 1e3 * statistics.median(xs), 1e3 * max(xs)))


if __name__ == "__main__":
    main()
