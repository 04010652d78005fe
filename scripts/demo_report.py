#!/usr/bin/python3
"""Estimates of a standd session next to sim_stand's truth; the pass/fail of scripts/demo.

    demo_report.py RESULT.json TRUTH.json [--n-sigma 4]

RESULT is a session's result.json (docs/formats.md: the main solve plus `variants`), TRUTH is
`sim_stand --print-truth`. For each triad it prints the main result (nonlinear scalar method,
encoder angles) and then the linear and vector methods with encoder and with commanded
angles, each parameter as estimate, sigma and error in sigmas, (estimate − truth)/sigma.
Each method is compared with the truth in its own form (docs/simulator.md, docs/formats.md):
nonlinear and vector with the exact P_jj − 1 and 2·P_jk (`exact` in the truth), linear with
the first-order M_jj and M_jk + M_kj. Biases are B for every method.

Exit status: 0 when every parameter of the main (nonlinear, encoder-angle) solve of both
triads is within n_sigma of truth; 1 otherwise, naming the parameters outside; 2 when the
files cannot be read. The variants are shown, not judged: commanded angles are expected to
be off wherever the table's true angles differ from the commanded ones.
"""

import argparse
import json
import sys

TRIADS = ("accelerometer", "gyroscope")
PARAMS = [("bias", 0, "bias.x"), ("bias", 1, "bias.y"), ("bias", 2, "bias.z"),
          ("scale_error", 0, "scale_error.x"), ("scale_error", 1, "scale_error.y"),
          ("scale_error", 2, "scale_error.z"),
          ("nonorthogonality", "xy", "nonorthogonality.xy"),
          ("nonorthogonality", "xz", "nonorthogonality.xz"),
          ("nonorthogonality", "yz", "nonorthogonality.yz")]
UNITS = {"accelerometer": "m/s²", "gyroscope": "rad/s"}


def truth_of(truth_triad, method):
    """The truth in the form `method` estimates: exact for nonlinear and vector."""
    if method == "linear":
        return truth_triad
    exact = dict(truth_triad["exact"])
    exact["bias"] = truth_triad["bias"]
    return exact


def pick(doc, group, key):
    """doc[group][key], or None where any of it is missing."""
    try:
        v = doc[group][key]
    except (KeyError, IndexError, TypeError):
        return None
    return v if isinstance(v, (int, float)) else None


def compare(est_triad, truth_triad):
    """[(name, truth, estimate, sigma, z)] for the nine parameters; None where unresolved."""
    rows = []
    for group, key, name in PARAMS:
        t = truth_triad[group][key]
        e, s = pick(est_triad, group, key), pick(est_triad.get("sigma"), group, key)
        z = (e - t) / s if e is not None and s is not None and s > 0 else None
        rows.append((name, t, e, s, z))
    return rows


def num(v, fmt):
    return fmt % v if v is not None else "—".rjust(len(fmt % 0.0))


def zcell(z, n_sigma):
    if z is None:
        return "   n/a "
    return "%+6.1f%s" % (z, "*" if abs(z) > n_sigma else " ")


def worst(rows):
    """(|z|, name) of the worst row; inf for an unresolved parameter."""
    w = (0.0, "")
    for name, _, _, _, z in rows:
        a = abs(z) if z is not None else float("inf")
        if a > w[0]:
            w = (a, name)
    return w


def print_main(triad, rows, n_sigma):
    print("  %-20s %12s %12s %9s %7s" % ("parameter", "truth", "estimate", "sigma", "err/σ"))
    for name, t, e, s, z in rows:
        print("  %-20s %+12.5e %s %s %s" % (name, t, num(e, "%+12.5e"), num(s, "%9.2e"),
                                            zcell(z, n_sigma)))


def print_pair(rows_enc, rows_cmd, n_sigma):
    print("  %-20s %12s | %12s %9s %7s | %12s %9s %7s" % (
        "parameter", "truth", "encoder", "sigma", "err/σ", "commanded", "sigma", "err/σ"))
    for (name, t, e1, s1, z1), (_, _, e2, s2, z2) in zip(rows_enc, rows_cmd):
        print("  %-20s %+12.5e | %s %s %s | %s %s %s" % (
            name, t, num(e1, "%+12.5e"), num(s1, "%9.2e"), zcell(z1, n_sigma),
            num(e2, "%+12.5e"), num(s2, "%9.2e"), zcell(z2, n_sigma)))


def triad_ok(est):
    return isinstance(est, dict) and est.get("identifiable", True) is not False


def report(result, truth, n_sigma):
    """Prints the report; returns the list of main-result failures (empty = pass)."""
    failures = []
    if (result.get("method"), result.get("angles")) != ("nonlinear", "encoder"):
        failures.append("the main result is %s/%s, not nonlinear/encoder" % (
            result.get("method"), result.get("angles")))
    axes = truth.get("table", {}).get("axes", {})
    if axes:
        print("The simulated table's true angles = commanded + bias + random (per move); "
              "its encoders see the true angle:")
        for name, a in axes.items():
            print("  %-6s bias %+6.1f″, random %4.1f″ (1σ), encoder noise %.1f″" % (
                name, a["bias_arcsec"], a["random_arcsec"], a["encoder_noise_arcsec"]))
    variants = {(v["method"], v["angles"]): v for v in result.get("variants", [])}
    summary = []
    for triad in TRIADS:
        est = result.get(triad)
        print("\n%s (%s; scale errors and pairs dimensionless)" % (triad, UNITS[triad]))
        if not triad_ok(est):
            reason = est.get("reason", "missing") if isinstance(est, dict) else "missing"
            print("  not identifiable: %s" % reason)
            failures.append("%s: not identifiable (%s)" % (triad, reason))
            continue
        print(" nonlinear scalar method, encoder angles (the result):")
        rows = compare(est, truth_of(truth[triad], "nonlinear"))
        print_main(triad, rows, n_sigma)
        w = worst(rows)
        summary.append((triad, "nonlinear", w, None))
        for name, t, e, s, z in rows:
            if z is None:
                failures.append("%s.%s: not estimated (estimate %s, sigma %s)" % (triad, name, e, s))
            elif abs(z) > n_sigma:
                failures.append("%s.%s: %.6g vs truth %.6g, %.1f sigma" % (triad, name, e, t, z))
        for method in ("vector", "linear"):
            enc, cmd = variants.get((method, "encoder")), variants.get((method, "commanded"))
            if not enc or not cmd or not triad_ok(enc.get(triad)) or not triad_ok(cmd.get(triad)):
                print(" %s method: not in the result" % method)
                continue
            print(" %s method, encoder vs commanded angles:" % method)
            t = truth_of(truth[triad], method)
            r_enc, r_cmd = compare(enc[triad], t), compare(cmd[triad], t)
            print_pair(r_enc, r_cmd, n_sigma)
            summary.append((triad, method, worst(r_enc), worst(r_cmd)))

    print("\nworst |error|/σ            encoder angles            commanded angles")
    for triad, method, w_enc, w_cmd in summary:
        cmd = "%6.1f  %-20s" % w_cmd if w_cmd else "     —"
        print("  %-13s %-9s %6.1f  %-20s %s" % (triad, method, w_enc[0], w_enc[1], cmd))
    print("* = beyond %g σ. The table's angle errors reach the solves that use commanded angles,"
          " most of all\nthe vector method, which uses the attitude directly (the scalar methods"
          " see a static step's\nangles only through small terms); the encoder-angle solves do"
          " not see them." % n_sigma)
    return failures


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("result")
    p.add_argument("truth")
    p.add_argument("--n-sigma", type=float, default=4.0)
    args = p.parse_args(argv)
    try:
        with open(args.result, encoding="utf-8") as f:
            result = json.load(f)
        with open(args.truth, encoding="utf-8") as f:
            truth = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        print("demo_report: %s" % e, file=sys.stderr)
        return 2
    failures = report(result, truth, args.n_sigma)
    if failures:
        print("\nFAIL: %d parameter(s) of the encoder-angle nonlinear solve not within %g σ of truth:"
              % (len(failures), args.n_sigma))
        for f in failures:
            print("  " + f)
        return 1
    print("\nPASS: all 18 parameters of the encoder-angle nonlinear solve within %g σ of truth"
          % args.n_sigma)
    return 0


if __name__ == "__main__":
    sys.exit(main())
