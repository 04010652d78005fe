#!/usr/bin/python3
"""Acceptance of `standcal plan-design` through the command line only: every figure it claims is
checked again with `standcal plan-check --json` on the file it wrote.

usage: test_plan_design.py STANDCAL SOURCE_DIR CASE
Cases:
  match_shipped   the reference stand (config/standd.example.toml), --match two-axis-24 and
                  rate-two-axis: plan-check exit 0, every sigma at most the smallest of the two
                  shipped plans', durations (with and without moves) at most 0.7 of theirs
                  together; limits copied; a second run writes the same file.
  foreign_stand   a stand written here (axes not the project's: outer axis tilted 10° from
                  horizontal, inner axis 35° from perpendicular, both with ±720° cable wraps,
                  slower drives): --match the same two plans' targets is not possible (their
                  attitudes are the reference stand's), so --budget-s 900 and --budget-s 1800:
                  plan-check exit 0 with travel inside ±720°, each within its budget, and the
                  longer budget's worst sigma no larger.
  errors          no --match/--budget-s (2), an unreadable match plan (1, named), a budget no
                  plan fits (3, saying so), a match plan calibrating nothing asked (2).
"""

import json
import os
import re
import subprocess
import sys
import tempfile

STANDCAL = SRC = None
FAILURES = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        FAILURES.append(what)


def run(*args):
    p = subprocess.run([STANDCAL] + list(args), capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def plan_check(plan, config):
    rc, out, err = run("plan-check", plan, "--config", config, "--json")
    return rc, (json.loads(out) if out.strip().startswith("{") else None), err


def sigmas(triad):
    s = triad["sigma"]
    return list(s["bias"]) + list(s["scale_error"]) + [s["nonorthogonality"][k] for k in ("xy", "xz", "yz")]


def case_match_shipped(tmp):
    config = os.path.join(SRC, "config/standd.example.toml")
    shipped = [os.path.join(SRC, "plans", p) for p in ("two-axis-24.toml", "rate-two-axis.toml")]
    out = os.path.join(tmp, "designed.toml")
    rc, stdout, err = run("plan-design", "--config", config, "--match", ",".join(shipped), "--out", out)
    check(rc == 0, "plan-design --match exits 0 (%d: %s)" % (rc, err.strip()))
    if rc != 0:
        return
    print(stdout)
    rc, designed, err = plan_check(out, config)
    check(rc == 0 and designed["ok"], "plan-check passes the designed plan (%d %s)" % (rc, err.strip()))
    refs = [plan_check(p, config)[1] for p in shipped]
    for triad in ("accelerometer", "gyroscope"):
        best = None
        for r in refs:
            if r[triad]["calibrate"]:
                v = sigmas(r[triad])
                best = v if best is None else [min(a, b) for a, b in zip(best, v)]
        got = sigmas(designed[triad])
        check(designed[triad]["calibrate"], "%s is calibrated by the designed plan" % triad)
        worst = max(g / b for g, b in zip(got, best))
        check(worst <= 1.0 + 1e-9, "%s: every sigma at most the shipped plans' (worst ratio %.4f)" % (triad, worst))
    total = sum(r["duration_s"] for r in refs)
    check(designed["duration_s"] <= 0.7 * total,
          "settling and acquisition %.0f s ≤ 0.7 × %.0f s (ratio %.3f)" % (designed["duration_s"], total, designed["duration_s"] / total))
    total_moves = sum(r["travel"]["duration_s"] for r in refs)
    check(designed["travel"]["duration_s"] <= 0.7 * total_moves,
          "with moves %.0f s ≤ 0.7 × %.0f s (ratio %.3f)" % (designed["travel"]["duration_s"], total_moves,
                                                         designed["travel"]["duration_s"] / total_moves))
    text = open(out).read()
    check(re.search(r"^# Designed by `standcal plan-design`", text, re.M) is not None, "header says how it was made")
    check("accelerometer = {bias = 0.05" in text and "gyroscope = {bias = 0.02" in text,
          "the shipped plans' [limits] are carried over")
    out2 = os.path.join(tmp, "again.toml")
    run("plan-design", "--config", config, "--match", ",".join(shipped), "--out", out2)
    check(open(out2).read().replace(out2, out) == text, "a second run writes the same plan (deterministic)")


FOREIGN = """
[daemon]
api = "unix:/tmp/none.sock"
station = "foreign"
state_dir = "/tmp/none"
[site]
latitude_deg = -33.9
height_m = 20.0
[stand]
base = {alpha_deg = 12.0, beta_deg = 0.0, gamma_deg = 0.0}
mount = {alpha_deg = 0.0, beta_deg = 0.0, gamma_deg = 0.0}
[table]
transport = "modbus-tcp"
host = "127.0.0.1"
port = 15020
unit_id = 3
%s
"""

AXIS = """
[[table.axis]]
name = "%s"
axis = %s
min_deg = -720.0
max_deg = 720.0
max_rate_dps = %s
max_accel_dps2 = %s
target = {register = %d, kind = "holding", type = "int32", word_order = "big", scale = 1.0e-4}
encoder = {register = %d, kind = "input", type = "int32", word_order = "big", scale = 1.0e-4}
rate = {register = %d, kind = "holding", type = "int32", word_order = "big", scale = 1.0e-3}
command = {register = %d, kind = "holding", type = "uint16", move = 1, rate = 2, stop = 0}
status = {register = %d, kind = "input", type = "uint16", in_position_bit = 0, fault_bit = 1}
"""


def case_foreign_stand(tmp):
    import math
    t10, t35 = math.radians(10), math.radians(35)
    axes = (AXIS % ("trunnion", "[%r, 0.0, %r]" % (math.cos(t10), math.sin(t10)), "90.0", "45.0", 0, 0, 2, 4, 2)
            + AXIS % ("platter", "[%r, 0.0, %r]" % (math.sin(t35), math.cos(t35)), "150.0", "60.0", 10, 10, 12, 14, 12))
    config = os.path.join(tmp, "foreign.toml")
    # The IMU section (signals) is the reference stand's; the noise is this stand's own.
    example = open(os.path.join(SRC, "config/standd.example.toml")).read()
    imu = example[example.index("\n[imu]\n"):example.index("\n[imu.noise]\n")]
    noise = "\n[imu.noise]\nacc_density = 1.0e-3\ngyro_density = 1.5e-4\n"
    open(config, "w").write(FOREIGN % axes + imu + noise)
    worst = {}
    for budget in (900, 1800):
        out = os.path.join(tmp, "foreign-%d.toml" % budget)
        rc, stdout, err = run("plan-design", "--config", config, "--budget-s", str(budget), "--out", out, "--json")
        check(rc == 0, "foreign stand, --budget-s %d: exit 0 (%d: %s)" % (budget, rc, err.strip()))
        if rc != 0:
            continue
        claimed = json.loads(stdout)
        rc, pc, err = plan_check(out, config)
        check(rc == 0 and pc["ok"], "foreign stand, budget %d: plan-check passes (%d %s)" % (budget, rc, err.strip()))
        check(pc["accelerometer"]["fully_observable"] and pc["gyroscope"]["fully_observable"],
              "both triads fully observable")
        check(pc["travel"]["duration_s"] <= budget, "stand time %.0f s within the budget %d s" % (pc["travel"]["duration_s"], budget))
        lo = min(min(s["low_deg"].values()) for s in pc["travel"]["steps"])
        hi = max(max(s["high_deg"].values()) for s in pc["travel"]["steps"])
        check(lo >= -720.0 and hi <= 720.0, "travel stays inside ±720° (%.1f° .. %.1f°)" % (lo, hi))
        check(abs(claimed["stand_s"] - pc["travel"]["duration_s"]) < 1e-6, "plan-design's stand time is plan-check's")
        worst[budget] = claimed["worst_normalised_sigma"]
    if len(worst) == 2:
        check(worst[1800] <= worst[900], "twice the budget, no larger worst sigma (%.3g vs %.3g)" % (worst[1800], worst[900]))


def case_errors(tmp):
    config = os.path.join(SRC, "config/standd.example.toml")
    out = os.path.join(tmp, "x.toml")
    rc, _, err = run("plan-design", "--config", config, "--out", out)
    check(rc == 2 and "--match" in err, "no request: exit 2 naming --match (%d %s)" % (rc, err.strip()))
    bad = os.path.join(tmp, "bad.toml")
    open(bad, "w").write('name = "bad"\n[[step]]\nangles_deg = {outer = "x"}\n')
    rc, _, err = run("plan-design", "--config", config, "--match", bad, "--out", out)
    check(rc == 1 and "bad.toml:3" in err, "a broken match plan: exit 1 at its line (%d %s)" % (rc, err.strip()))
    rc, _, err = run("plan-design", "--config", config, "--budget-s", "5", "--out", out)
    check(rc == 3 and "budget" in err, "a 5 s budget: exit 3 saying so (%d %s)" % (rc, err.strip()))
    rc, _, err = run("plan-design", "--config", config, "--calibrate", "gyroscope", "--match",
                     os.path.join(SRC, "plans/two-axis-24.toml"), "--out", out)
    check(rc == 2 and "gyroscope" in err, "gyroscope asked, only an accelerometer plan to match: exit 2 (%d %s)" % (rc, err.strip()))
    check(not os.path.exists(out), "no file written by a failed design")


def main():
    global STANDCAL, SRC
    STANDCAL, SRC, case = sys.argv[1], sys.argv[2], sys.argv[3]
    with tempfile.TemporaryDirectory() as tmp:
        {"match_shipped": case_match_shipped, "foreign_stand": case_foreign_stand,
         "errors": case_errors}[case](tmp)
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        sys.exit(1)


if __name__ == "__main__":
    main()
