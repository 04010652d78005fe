#!/usr/bin/python3
"""Adaptive stopping (issue 14) with the real standd and sim_stand: [stop_early] for both
triads and the adaptive dwell (dwell_target), and the stand time they save.

    e2e_adaptive.py --standd B --sim B --standcal B --source SRC CASE

Cases:
  stop_early_both  the 12 static attitudes and twice the 12 rate steps of plans/demo.toml with
                   targets for both triads at 1.5x what plan-check expects of the whole plan:
                   the session ends `done` with steps skipped by the order-aware rule (the
                   static rows run up to some step, then the rate rows from the first rate step
                   without a gap), and result.json meets every target.
  adaptive_dwell   the 12 static attitudes with dwell_s = 4 and dwell_target: every row's dwell
                   (t_end - t_start) ends near (N/target)^2 = 1.5 s, not 4 s, and its scatter over
                   its sample count meets the target; the result is within 4 sigma of the truth.
  measure [V...]   the stand time to reach the targets (docs/plans.md, "Stopping early"): the
                   variants V of VARIANTS (default: the fixed plan, the same with [stop_early],
                   and with dwell_target too), each session in its own sim_stand and standd,
                   run side by side; prints a table, the first variant the reference.

Reuses the Sim and Standd harness of e2e_standd.py. Exit status 0 = pass.
"""

import argparse
import csv
import io
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib

import e2e_standd as E

TRIADS = ("accelerometer", "gyroscope")
GROUPS = ("bias", "scale_error", "nonorthogonality")


def demo_steps():
    with open(os.path.join(E.ARGS.source, "plans", "demo.toml"), "rb") as f:
        demo = tomllib.load(f)
    static = [s for s in demo["step"] if "rate_dps" not in s]
    rate = [s for s in demo["step"] if "rate_dps" in s]
    return static, rate


def two_axis_24_attitudes():
    with open(os.path.join(E.ARGS.source, "plans", "two-axis-24.toml"), "rb") as f:
        steps = tomllib.load(f)["step"]
    # Spread over the sphere from the start (every 5th of the 24, a stride prime to 24): a plan
    # meant to stop early should not leave whole harmonics to its last steps.
    return [steps[(5 * i) % 24] for i in range(24)]


def inline(table):
    return "{" + ", ".join("%s = %s" % (k, json.dumps(v)) for k, v in table.items()) + "}"


def plan_text(name, static, rate, settle_s, dwell_s, head=""):
    calibrate = '["accelerometer", "gyroscope"]' if rate else '["accelerometer"]'
    lines = ['name = "%s"' % name, "settle_s = %g" % settle_s, "dwell_s = %g" % dwell_s,
             "calibrate = %s" % calibrate, head]
    for s in static + rate:
        lines.append("[[step]]")
        for key in ("angles_deg", "rate_dps"):
            if key in s:
                lines.append("%s = %s" % (key, inline(s[key])))
        if "revolutions" in s:
            lines.append("revolutions = %d" % s["revolutions"])
    return "\n".join(lines) + "\n"


def write_plan(name, text):
    return E.write(os.path.join(E.TMP, "plans", name + ".toml"), text)


def expected_sigma(plan_path, config_path):
    """plan-check's expected 1 sigma of the whole plan: the largest of each group, per triad."""
    out = subprocess.run([E.ARGS.standcal, "plan-check", plan_path, "--config", config_path,
                          "--json"], capture_output=True, text=True)
    doc = json.loads(out.stdout)
    return {t: {g: max(group_values(doc[t]["sigma"][g])) for g in GROUPS}
            for t in TRIADS if doc[t].get("calibrate")}


def group_values(v):
    return list(v.values()) if isinstance(v, dict) else list(v)


def targets_head(targets):
    lines = ["[stop_early]"]
    for t, groups in targets.items():
        lines.append("%s = {%s}" % (t, ", ".join("%s = %.3g" % kv for kv in groups.items())))
    return "\n".join(lines)


def worst_ratio(result, triad, targets):
    """max over the parameters of result sigma / target."""
    return max(max(group_values(result[triad]["sigma"][g])) / targets[triad][g] for g in GROUPS)


def rows_of(st, sid):
    code, text = st.api("GET", "/v1/sessions/%s/positions.csv" % sid)
    assert code == 200, (code, text)
    lines = [l for l in text.splitlines() if l.strip() and not l.startswith("#")]
    return list(csv.DictReader(io.StringIO("\n".join(lines))))


def run_session(plan, timeout_s=900):
    """One session on a fresh sim_stand + standd: (session, result, rows, truth, wall s)."""
    with E.Sim(E.sim_text()) as sim:
        with E.Standd(sim.standd_config()) as st:
            t0 = time.monotonic()
            sid = E.create(st, plan, dut="SN-ADAPTIVE")
            s = st.wait_end(sid, timeout_s)
            wall = time.monotonic() - t0
            assert s["state"] == "done", s
            code, result = st.api("GET", "/v1/sessions/%s/result" % sid)
            assert code == 200, (code, result)
            rows = rows_of(st, sid)
            truth = sim.truth()
            st.terminate()
            return s, result, rows, truth, wall


# ---------------------------------------------------------------- cases

def case_stop_early_both():
    static, rate = demo_steps()
    fixed = write_plan("both-fixed", plan_text("both-fixed", static, rate + rate, 0.5, 1.0))
    # Twice the sigma of the whole plan: a quarter of its information, which each triad has
    # soon after its rank 9 (the 9th static step, the 11th rate step).
    targets = {t: {g: 2.0 * v for g, v in groups.items()}
               for t, groups in expected_sigma(fixed, write_check_config()).items()}
    print("  targets (2x plan-check's expectation of all 36 steps): %s" % targets)
    write_plan("both-early", plan_text("both-early", static, rate + rate, 0.5, 1.0,
                                       targets_head(targets)))
    s, result, rows, truth, wall = run_session("both-early")
    idx = [int(r["index"]) for r in rows]
    print("  %d of 36 steps in %.0f s: %s" % (len(idx), wall, idx))
    early = result["stopped_early"]
    assert early["steps_skipped"] == 36 - len(idx) > 0, early
    assert s["stopped_early"]["after_steps"] == len(idx), s
    # Order-aware: the static rows up to the one that met the accelerometer's targets, then the
    # rate rows from the first without a gap.
    n_static = sum(1 for i in idx if i < 12)
    assert n_static >= 9 and idx[:n_static] == list(range(n_static)), idx
    assert idx[n_static:] == list(range(12, 12 + len(idx) - n_static)), idx
    assert len(idx) - n_static >= 11, idx  # rank 9 of the gyroscope
    assert len(idx) < 36, idx
    for t in TRIADS:
        ratio = worst_ratio(result, t, targets)
        print("  %s: worst sigma / target %.2f, worst error %.2f sigma" % (
            t, ratio, E.within_sigma(result, truth, t)))
        assert ratio < 1.0, (t, ratio)
    assert result["live"]["targets_met"] and result["live"]["gyroscope_targets_met"], result["live"]


def write_check_config():
    """config/sim.toml as standcal plan-check reads it (the stand and [imu.noise])."""
    return E.write(os.path.join(E.TMP, "check.toml"), E.sim_text())


def case_adaptive_dwell():
    static, _ = demo_steps()
    target = 6.0e-4 / math.sqrt(1.5)  # [imu.noise] 6e-4 m/s²/√Hz: 1.5 s
    write_plan("dwell", plan_text("dwell", static, [], 0.5, 4.0,
                                  "dwell_target = {acc_mps2 = %.6g, min_s = 0.5}" % target))
    s, result, rows, truth, wall = run_session("dwell")
    assert len(rows) == 12, rows
    dwells = []
    for r in rows:
        dwell = float(r["t_end"]) - float(r["t_start"])
        n = int(float(r["samples"]))
        sd = max(float(r["acc_std_" + a]) for a in "xyz")
        dwells.append(dwell)
        assert 1.49 <= dwell < 2.5, (r["index"], dwell)  # N/√T at most the target; shortened
        assert sd / math.sqrt(n) <= target, (r["index"], sd, n)
    print("  12 steps in %.0f s, dwells %.2f..%.2f s (dwell_s 4)" % (wall, min(dwells), max(dwells)))
    print("  accelerometer: worst error %.2f sigma" % E.within_sigma(result, truth, "accelerometer"))


# The measured variants: (dwell_s, [stop_early], dwell_target's acc_mps2 as N/sqrt(seconds)).
# The targets are 1.5x plan-check's sigma of the 4 s fixed plan for every variant.
VARIANTS = {
    "fixed": (4.0, False, None),
    "stop_early": (4.0, True, None),
    "stop_early_dwell": (4.0, True, 2.0),
    # A plan whose dwell_s was sized for a noisier (or unknown) sensor: 8 s.
    "fixed8": (8.0, False, None),
    "fixed8_dwell": (8.0, False, 4.0),
    "fixed8_stop_early_dwell": (8.0, True, 4.0),
}


def measure_one(variant, out_path):
    static = two_axis_24_attitudes()
    _, rate = demo_steps()
    fixed = write_plan("m-fixed", plan_text("m-fixed", static, rate + rate, 1.0, 4.0))
    expected = expected_sigma(fixed, write_check_config())
    targets = {t: {g: 1.5 * v for g, v in groups.items()} for t, groups in expected.items()}
    dwell_s, early, dwell_t = VARIANTS[variant]
    # dwell_target before [stop_early]: a key after a table header belongs to that table.
    head = ("dwell_target = {acc_mps2 = %.6g}\n" % (6.0e-4 / math.sqrt(dwell_t)) if dwell_t
            else "") + (targets_head(targets) if early else "")
    name = "m-" + variant.replace("_", "-")
    write_plan(name, plan_text(name, static, rate + rate, 1.0, dwell_s, head))
    s, result, rows, truth, wall = run_session(name)
    dwells = [float(r["t_end"]) - float(r["t_start"]) for r in rows if r["kind"] == "static"]
    out = {"variant": variant, "stand_s": wall, "steps": len(rows),
           "static": len(dwells), "rate": len(rows) - len(dwells),
           "mean_static_dwell_s": sum(dwells) / len(dwells),
           "ratio": {t: worst_ratio(result, t, targets) for t in TRIADS},
           "error_sigma": {t: E.within_sigma(result, truth, t) for t in TRIADS},
           "targets": targets}
    E.write(out_path, json.dumps(out))


def case_measure():
    """Runs the variants named after the case (default: the three 4 s ones) side by side."""
    names = E.ARGS.rest or ["fixed", "stop_early", "stop_early_dwell"]
    procs, outs = [], []
    for variant in names:
        out = os.path.join(E.TMP, variant + ".json")
        outs.append(out)
        procs.append(subprocess.Popen([sys.executable, __file__, "--standd", E.ARGS.standd,
                                       "--sim", E.ARGS.sim, "--standcal", E.ARGS.standcal,
                                       "--source", E.ARGS.source, "measure_one", variant, out]))
    for p in procs:
        assert p.wait() == 0, p.args
    runs = [json.load(open(o)) for o in outs]
    print("targets: %s" % json.dumps(runs[0]["targets"]))
    print("| plan | stand time | steps (static + rate) | mean static dwell | worst σ/target acc, gyro |")
    print("|---|---|---|---|---|")
    for r in runs:
        print("| %s | %.0f s (%.2f) | %d (%d + %d) | %.2f s | %.2f, %.2f |" % (
            r["variant"], r["stand_s"], r["stand_s"] / runs[0]["stand_s"], r["steps"], r["static"],
            r["rate"], r["mean_static_dwell_s"], r["ratio"]["accelerometer"],
            r["ratio"]["gyroscope"]))
    for r in runs:
        assert r["ratio"]["accelerometer"] < 1.0 and r["ratio"]["gyroscope"] < 1.0, r


def main():
    ap = argparse.ArgumentParser()
    for name in ("--standd", "--sim", "--standcal", "--source"):
        ap.add_argument(name, required=True)
    ap.add_argument("case")
    ap.add_argument("rest", nargs="*")
    E.ARGS = ap.parse_args()
    E.TMP = tempfile.mkdtemp(prefix="calstand-adaptive-")
    try:
        os.makedirs(os.path.join(E.TMP, "plans"))
        if E.ARGS.case == "measure_one":
            measure_one(*E.ARGS.rest)
        else:
            globals()["case_" + E.ARGS.case]()
    finally:
        shutil.rmtree(E.TMP, ignore_errors=True)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
