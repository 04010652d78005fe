#!/usr/bin/python3
"""The pass/fail logic of scripts/demo_report.py (what ./scripts/demo exits with), on
fabricated result.json / truth.json pairs: no build, no session, under a second.

    test_demo_report.py SRC

Each case writes a truth in `sim_stand --print-truth`'s keys and a result whose estimates are
truth + k·sigma with chosen k, runs the script as scripts/demo does and checks its exit status
and the names it prints. The boundary is |k| = 4 (the demo's 4 σ): 3.9 passes, 4.1 fails.
"""

import copy
import json
import os
import subprocess
import sys
import tempfile

SRC = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
SCRIPT = os.path.join(SRC, "scripts", "demo_report.py")
KEYS = [("bias", 0), ("bias", 1), ("bias", 2), ("scale_error", 0), ("scale_error", 1),
        ("scale_error", 2), ("nonorthogonality", "xy"), ("nonorthogonality", "xz"),
        ("nonorthogonality", "yz")]


def triad_truth(base):
    """First-order and exact forms made 1e-4 apart, far more than the sigmas below."""
    first = {"bias": [base, -base, 2 * base], "scale_error": [0.015, -0.011, 0.018],
             "nonorthogonality": {"xy": 1e-3, "xz": 7e-4, "yz": 1.3e-3}}
    exact = {"scale_error": [v + 1e-4 for v in first["scale_error"]],
             "nonorthogonality": {k: v - 1e-4 for k, v in first["nonorthogonality"].items()}}
    return dict(first, exact=exact, misalignment=[[0.0] * 3] * 3)


TRUTH = {"accelerometer": triad_truth(0.085), "gyroscope": triad_truth(0.012),
         "seed": 1, "site": {"latitude_deg": 50.45, "gravity_mps2": 9.8105},
         "table": {"axes": {"outer": {"bias_arcsec": 45.0, "random_arcsec": 15.0,
                                      "encoder_noise_arcsec": 1.0},
                            "inner": {"bias_arcsec": -38.0, "random_arcsec": 15.0,
                                      "encoder_noise_arcsec": 1.0}}}}
SIGMA = 1e-5


def estimate(truth_triad, exact, offsets=None):
    """A TRIAD block at truth + k·SIGMA, k from offsets {(group, key): k} (default 0.5)."""
    ref = copy.deepcopy(truth_triad)
    if exact:
        ref.update(truth_triad["exact"])
    out = {"bias": [0.0] * 3, "scale_error": [0.0] * 3, "nonorthogonality": {},
           "sigma": {"bias": [SIGMA] * 3, "scale_error": [SIGMA] * 3,
                     "nonorthogonality": {k: SIGMA for k in ("xy", "xz", "yz")}},
           "rank": 9, "unobservable": []}
    for group, key in KEYS:
        k = (offsets or {}).get((group, key), 0.5)
        out[group][key] = ref[group][key] + k * SIGMA
    return out


def result(acc=None, gyro=None, cmd_offset=50.0):
    """Main solve from the offsets; commanded variants cmd_offset σ off everywhere."""
    far = {k: cmd_offset for k in KEYS}
    variants = []
    for method in ("linear", "vector"):
        exact = method == "vector"
        variants.append({"method": method, "angles": "encoder",
                         "accelerometer": estimate(TRUTH["accelerometer"], exact),
                         "gyroscope": estimate(TRUTH["gyroscope"], exact)})
        variants.append({"method": method, "angles": "commanded",
                         "accelerometer": estimate(TRUTH["accelerometer"], exact, far),
                         "gyroscope": estimate(TRUTH["gyroscope"], exact, far)})
    return {"method": "nonlinear", "angles": "encoder",
            "site": {"latitude_deg": 50.45, "gravity_mps2": 9.8105},
            "accelerometer": estimate(TRUTH["accelerometer"], True, acc),
            "gyroscope": estimate(TRUTH["gyroscope"], True, gyro),
            "variants": variants}


def run(tmp, res, truth=TRUTH):
    rp, tp = os.path.join(tmp, "result.json"), os.path.join(tmp, "truth.json")
    with open(rp, "w", encoding="utf-8") as f:
        json.dump(res, f)
    with open(tp, "w", encoding="utf-8") as f:
        json.dump(truth, f)
    r = subprocess.run(["/usr/bin/python3", SCRIPT, rp, tp], capture_output=True, text=True,
                       timeout=30)
    return r.returncode, r.stdout + r.stderr


def expect(name, got, rc, must=(), must_not=()):
    code, out = got
    ok = code == rc and all(m in out for m in must) and not any(m in out for m in must_not)
    print("%s %s (exit %d, want %d)" % ("ok  " if ok else "FAIL", name, code, rc))
    if not ok:
        print(out)
    return ok


def main():
    ok = True
    with tempfile.TemporaryDirectory(prefix="demo-report-") as tmp:
        everywhere = {k: 3.9 for k in KEYS}
        ok &= expect("every parameter at +3.9 σ passes",
                     run(tmp, result(everywhere, {k: -3.9 for k in KEYS})), 0, ["PASS"])
        ok &= expect("one gyro scale error at +4.1 σ fails and is named",
                     run(tmp, result(gyro={("scale_error", 1): 4.1})), 1,
                     ["FAIL: 1 parameter", "gyroscope.scale_error.y"],
                     ["accelerometer.scale_error.y:"])
        ok &= expect("an accelerometer bias at -4.1 σ fails",
                     run(tmp, result(acc={("bias", 2): -4.1})), 1, ["accelerometer.bias.z"])
        ok &= expect("commanded-angle variants 50 σ off do not fail the demo",
                     run(tmp, result()), 0, ["PASS", "50.0"])
        # Estimates exactly on the exact form are 10 σ from the first-order one: passing
        # shows the nonlinear solve is judged against `exact`.
        ok &= expect("nonlinear judged against the exact truth",
                     run(tmp, result({k: 0.0 for k in KEYS})), 0, ["PASS"])
        r = result()
        r["gyroscope"] = {"identifiable": False, "reason": "no rate steps"}
        ok &= expect("a non-identifiable gyroscope fails", run(tmp, r), 1, ["no rate steps"])
        r = result()
        r["accelerometer"]["nonorthogonality"]["xy"] = None
        r["accelerometer"]["sigma"]["nonorthogonality"]["xy"] = None
        ok &= expect("an unestimated parameter fails", run(tmp, r), 1,
                     ["accelerometer.nonorthogonality.xy: not estimated"])
        r = result()
        r["method"] = "linear"
        ok &= expect("a main result that is not nonlinear/encoder fails", run(tmp, r), 1,
                     ["not nonlinear/encoder"])
        r = result()
        del r["variants"]
        ok &= expect("a result without variants still judges the main solve", run(tmp, r), 0,
                     ["PASS", "not in the result"])
        with open(os.path.join(tmp, "bad.json"), "w", encoding="utf-8") as f:
            f.write("{")
        code = subprocess.run(["/usr/bin/python3", SCRIPT, os.path.join(tmp, "bad.json"),
                               os.path.join(tmp, "truth.json")], capture_output=True).returncode
        ok &= expect("an unreadable result exits 2", (code, ""), 2)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
