#!/usr/bin/python3
"""Acceptance of issue 2 for `standcal solve`, on data from gen_positions.py (numpy only,
written from docs/calibration.md and docs/formats.md, no project code).

usage: test_solve.py STANDCAL [CASE ...]
Cases: paper_noise_free, mems_noisy, six_positions, euler_form, errors, gravity_latitude,
single_triad.
Every case is seeded; each prints what it checked. Exit 0 when every check passes.
"""

import json
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_positions as gp  # noqa: E402

STANDCAL = None
LAT = 50.45
G = 9.8107  # a measured local g, passed with --gravity (the project's Somigliana is not used)
FAILURES = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        FAILURES.append(what)


def run(args):
    p = subprocess.run([STANDCAL] + args, capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def solve(path, *extra):
    rc, out, err = run(["solve", path, "--json", "-"] + list(extra))
    if rc != 0:
        raise AssertionError("standcal solve %s failed (%d): %s" % (path, rc, err))
    return json.loads(out)


def estimates(triad_json, key="value"):
    """The 9 parameters (or their sigma) of a result.json triad in gp.NAMES order; None for null."""
    src = triad_json if key == "value" else triad_json["sigma"]
    v = list(src["bias"]) + list(src["scale_error"]) + [src["nonorthogonality"][k] for k in ("xy", "xz", "yz")]
    return v


def normalised(v, ref):
    """Biases divided by the reference magnitude (g or W), the rest as they are."""
    v = np.array(v, dtype=float)
    v[:3] /= ref
    return v


# ---------------------------------------------------------------------------------------------
def case_paper_noise_free(tmp):
    """(a) Noise-free, parameters 1e-4..1e-3, 24 random attitudes, gyro at Earth rate only.
    Linear within 2e-6 of the first-order truth (its error is second order in the
    parameters: <= a few (1e-3)^2), nonlinear within 1e-9 of the exact truth (P, B): the
    only error is rounding of the 17-digit CSV and the solver's convergence."""
    rng = np.random.default_rng(20261214)
    truth = gp.paper_truth(rng, G)
    rows = [gp.static_row(gp.random_quaternion(rng), truth, G, LAT) for _ in range(24)]
    path = os.path.join(tmp, "paper.csv")
    # Columns shuffled and an unknown column added: docs/formats.md allows both.
    gp.write_csv(path, rows, shuffle_rng=rng, extra_column=True)
    res = {m: solve(path, "--latitude", str(LAT), "--gravity", repr(G), "--method", m)
           for m in ("linear", "nonlinear")}
    for triad, ref in (("accelerometer", G), ("gyroscope", gp.EARTH_RATE)):
        M, B = truth[triad]["M"], truth[triad]["B"]
        exact, _ = gp.exact_parameters(M, B)
        first = gp.first_order_parameters(M, B)
        for method, want, tol in (("linear", first, 2e-6), ("nonlinear", exact, 1e-9)):
            t = res[method][triad]
            check(t.get("rank") == 9, "%s %s: rank 9 (got %s)" % (method, triad, t.get("rank")))
            err = np.abs(normalised(estimates(t), ref) - normalised(want, ref))
            check(err.max() < tol, "%s %s: max |estimate - truth| (biases / %s) = %.3g < %g"
                  % (method, triad, "g" if triad == "accelerometer" else "W", err.max(), tol))
    check(res["nonlinear"]["method"] == "nonlinear" and res["linear"]["method"] == "linear",
          "result.json names the method")
    check(res["nonlinear"]["site"]["latitude_deg"] == LAT and res["nonlinear"]["site"]["gravity_mps2"] == G,
          "result.json site: latitude and --gravity as given")
    # Without --latitude: the gyroscope is not identifiable, the accelerometer still solved.
    r = solve(path, "--gravity", repr(G))
    gy = r["gyroscope"]
    check(gy.get("identifiable") is False and isinstance(gy.get("reason"), str) and gy["reason"],
          "no --latitude: gyroscope {identifiable: false, reason}")
    check(r["site"]["latitude_deg"] is None, "no --latitude: site.latitude_deg is null")
    check(r["accelerometer"].get("rank") == 9, "no --latitude: accelerometer still solved")
    # --json FILE writes the same document; the table goes to stdout.
    out_json = os.path.join(tmp, "result.json")
    rc, out, _ = run(["solve", path, "--latitude", str(LAT), "--gravity", repr(G), "--json", out_json])
    with open(out_json) as f:
        doc = json.load(f)
    check(rc == 0 and doc == res["nonlinear"], "--json FILE writes the same document as --json -")
    check("bias.x" in out and "condition number" in out and "residual rms" in out,
          "the readable table names parameters, condition number and residual rms")


# ---------------------------------------------------------------------------------------------
def crb_sigma(rows, triad, M, B, key):
    """Cramér-Rao bound of the 9 parameters of the attitude-free model.

    Per row the exact residual r(theta; y) = |P^-1 (y - B)| - |x| (docs/calibration.md), with theta =
    (B, e, p) and P = I + [[e_x, p_xy/2, p_xz/2], [., e_y, p_yz/2], [., ., e_z]]. The row's
    noise is y's mean noise, cov = std^2/samples I, so var(r) = grad_y r^T cov grad_y r. The
    Fisher information is sum J^T J / var(r) with J = d r / d theta by central differences at
    the truth on noise-free y (the expected information). Returns sqrt(diag(F^-1))."""
    exact, _ = gp.exact_parameters(M, B)

    def P_of(th):
        e, p = th[3:6], th[6:9]
        return np.eye(3) + np.array([[e[0], p[0] / 2, p[1] / 2],
                                     [p[0] / 2, e[1], p[2] / 2],
                                     [p[1] / 2, p[2] / 2, e[2]]])

    def resid(th, y, xnorm):
        return np.linalg.norm(np.linalg.solve(P_of(th), y - th[:3])) - xnorm

    F = np.zeros((9, 9))
    for r in rows:
        if triad == "accelerometer" and r["kind"] != "static":
            continue
        if triad == "gyroscope" and r["kind"] != "rate":
            continue
        x = r[key + "_ref"]
        y = (np.eye(3) + M) @ x + B  # noise-free mean
        xn = np.linalg.norm(x)
        J = np.zeros(9)
        for k in range(9):
            h = 1e-6 * (np.linalg.norm(B) if k < 3 else 1.0)
            d = np.zeros(9)
            d[k] = h
            J[k] = (resid(exact + d, y, xn) - resid(exact - d, y, xn)) / (2 * h)
        Pinv = np.linalg.inv(P_of(exact))
        u = Pinv @ (y - exact[:3])
        gy = Pinv.T @ u / np.linalg.norm(u)
        var = (r[key + "_std"][0] ** 2 / r["samples"]) * gy @ gy
        F += np.outer(J, J) / var
    return np.sqrt(np.diag(np.linalg.inv(F)))


def case_mems_noisy(tmp):
    """(b) MEMS-size errors, noisy means with *_std and samples, rate steps for the gyro.

    Noise per sample: acc 0.02 m/s^2, gyro 0.005 rad/s; samples 400..4000 per row (so rows
    have different noise of the mean) and rate steps of 0.2..2 rad/s (different reference
    magnitudes): the weighting must follow both. Every nonlinear estimate within 5 of its
    reported sigma (for a correct sigma a 5-sigma miss among 18 Gaussian estimates has
    probability 1e-5), and reported sigma / CRB in [1/2.5, 2.5]."""
    rng = np.random.default_rng(7)
    truth = gp.mems_truth(rng)
    acc_std, gyro_std = 0.02, 0.005
    rows = []
    for _ in range(24):
        q = gp.random_quaternion(rng)
        n = int(rng.integers(400, 4000))
        rows.append(gp.static_row(q, truth, G, LAT, rng, acc_std, gyro_std, n))
    for _ in range(24):
        q = gp.random_quaternion(rng)
        spin = rng.normal(size=3)
        spin *= rng.uniform(0.2, 2.0) / np.linalg.norm(spin)
        n = int(rng.integers(400, 4000))
        rows.append(gp.rate_row(q, spin, truth, G, LAT, rng, acc_std, gyro_std, n))
    path = os.path.join(tmp, "mems.csv")
    gp.write_csv(path, rows, shuffle_rng=rng)
    res = solve(path, "--latitude", str(LAT), "--gravity", repr(G))
    for triad, key in (("accelerometer", "acc"), ("gyroscope", "gyro")):
        M, B = truth[triad]["M"], truth[triad]["B"]
        exact, _ = gp.exact_parameters(M, B)
        t = res[triad]
        check(t.get("rank") == 9, "mems %s: rank 9" % triad)
        check(t.get("sigma_from_residuals") is False, "mems %s: sigma from the stated noise" % triad)
        est = np.array(estimates(t), dtype=float)
        sig = np.array(estimates(t, "sigma"), dtype=float)
        z = (est - exact) / sig
        check(np.all(np.abs(z) < 5), "mems %s: every |estimate - truth| / sigma < 5 (max %.2f)"
              % (triad, np.abs(z).max()))
        crb = crb_sigma(rows, triad, M, B, key)
        ratio = sig / crb
        check(np.all((ratio > 1 / 2.5) & (ratio < 2.5)),
              "mems %s: reported sigma / Cramér-Rao in [0.4, 2.5] (%.3f .. %.3f)"
              % (triad, ratio.min(), ratio.max()))
        check(not t.get("outlier_rows"), "mems %s: no row flagged" % triad)
    # A table that had not settled: static row 5's accelerometer mean off by 0.01 m/s^2
    # (~30 sigma of that mean, 0.02/sqrt(>=400) <= 1e-3) along its reference. It must be flagged
    # by its index, and no other row with it.
    bad = [dict(r) for r in rows]
    ref = bad[5]["acc_ref"]
    bad[5]["acc"] = bad[5]["acc"] + 0.01 * ref / np.linalg.norm(ref)
    path = os.path.join(tmp, "mems_outlier.csv")
    gp.write_csv(path, bad)
    res = solve(path, "--latitude", str(LAT), "--gravity", repr(G))
    check(res["accelerometer"]["outlier_rows"] == [5],
          "mems: an unsettled row is flagged by its index (%s)" % res["accelerometer"]["outlier_rows"])


# ---------------------------------------------------------------------------------------------
def case_six_positions(tmp):
    """(c) The 6-position set (each body axis up and down), with 6 rate steps about the
    vertical for the gyro: rank 6, the three pairs unobservable and null, biases and scale
    errors right. Noise-free; the pairs enter |y| only at second order, so with pairs of
    <= 2e-3 the scale errors are off by <= ~4e-6 and the normalised biases likewise: 2e-5."""
    rng = np.random.default_rng(66)
    truth = gp.paper_truth(rng, G)
    for triad in truth:  # make the pairs clearly non-zero
        truth[triad]["M"] *= 2
    rows = [gp.static_row(q, truth, G, LAT) for q in gp.six_positions()]
    rows += [gp.rate_row(q, 1.0 * gp.dcm(q)[:, 2], truth, G, LAT) for q in gp.six_positions()]
    path = os.path.join(tmp, "six.csv")
    gp.write_csv(path, rows)
    pairs = {"nonorthogonality.xy", "nonorthogonality.xz", "nonorthogonality.yz"}
    for method in ("nonlinear", "linear"):
        res = solve(path, "--latitude", str(LAT), "--gravity", repr(G), "--method", method)
        for triad, ref in (("accelerometer", G), ("gyroscope", gp.EARTH_RATE)):
            t = res[triad]
            check(t.get("rank") == 6, "six %s %s: rank 6 (got %s)" % (method, triad, t.get("rank")))
            check(pairs <= set(t.get("unobservable", [])),
                  "six %s %s: the three pairs in unobservable (%s)" % (method, triad, t.get("unobservable")))
            check(all(v is None for v in t["nonorthogonality"].values()),
                  "six %s %s: pairs are null" % (method, triad))
            exact = gp.first_order_parameters(truth[triad]["M"], truth[triad]["B"])
            # Bias of the gyro here is relative to the spin rate (1 rad/s), not to W.
            r0 = G if triad == "accelerometer" else 1.0
            est = np.array(estimates(t)[:6], dtype=float)
            err = np.abs(normalised(est, r0) - normalised(exact[:6], r0))
            check(err.max() < 2e-5, "six %s %s: biases (/%s) and scale errors within 2e-5 (%.2g)"
                  % (method, triad, "g" if r0 == G else "1 rad/s", err.max()))


    # The same set with noisy means (acc 0.02 m/s^2, gyro 0.005 rad/s a sample, 1000 samples,
    # each position twice): still rank 6 with the pairs named, and every estimate within
    # 5 sigma plus the pairs' second-order effect (4e-6 relative) of truth.
    rows = []
    for rep in range(2):
        rows += [gp.static_row(q, truth, G, LAT, rng, 0.02, 0.005, 1000) for q in gp.six_positions()]
        rows += [gp.rate_row(q, 1.0 * gp.dcm(q)[:, 2], truth, G, LAT, rng, 0.02, 0.005, 1000)
                 for q in gp.six_positions()]
    path = os.path.join(tmp, "six_noisy.csv")
    gp.write_csv(path, rows)
    res = solve(path, "--latitude", str(LAT), "--gravity", repr(G))
    for triad in ("accelerometer", "gyroscope"):
        t = res[triad]
        r0 = G if triad == "accelerometer" else 1.0
        check(t.get("rank") == 6 and pairs <= set(t.get("unobservable", [])),
              "six noisy %s: rank 6, pairs unobservable (%s, %s)" % (triad, t.get("rank"), t.get("unobservable")))
        exact = gp.first_order_parameters(truth[triad]["M"], truth[triad]["B"])
        est = np.array(estimates(t)[:6], dtype=float)
        sig = np.array(estimates(t, "sigma")[:6], dtype=float)
        tol = 5 * sig + 4e-6 * np.array([r0] * 3 + [1.0] * 3)
        check(np.all(np.abs(est - exact[:6]) < tol), "six noisy %s: biases and scale errors within 5 sigma (max z %.2f)"
              % (triad, np.max(np.abs(est - exact[:6]) / sig)))


# ---------------------------------------------------------------------------------------------
def case_euler_form(tmp):
    """(d) The same positions with the attitude as alpha_deg, beta_deg, gamma_deg give the
    same result as with qw..qz (the quaternion written by the paper's half-angle formulas).
    The two files differ only in rounding of the last digit: 1e-10 on every parameter."""
    rng = np.random.default_rng(4)
    truth = gp.paper_truth(rng, G)
    euler = [tuple(rng.uniform(-180, 180, 3)) for _ in range(24)]
    rows = []
    for e in euler:
        q = gp.quat_from_euler_krylov(*np.radians(e))
        assert np.allclose(gp.dcm(q), gp.dcm_from_euler_krylov(*np.radians(e)), atol=1e-14)
        rows.append(gp.static_row(q, truth, G, LAT))
    pq, pe = os.path.join(tmp, "quat.csv"), os.path.join(tmp, "euler.csv")
    gp.write_csv(pq, rows)
    gp.write_csv(pe, rows, attitude="euler", euler=euler, shuffle_rng=rng)
    for method in ("linear", "nonlinear", "vector"):
        a = solve(pq, "--latitude", str(LAT), "--gravity", repr(G), "--method", method)
        b = solve(pe, "--latitude", str(LAT), "--gravity", repr(G), "--method", method)
        for triad, ref in (("accelerometer", G), ("gyroscope", gp.EARTH_RATE)):
            d = np.abs(normalised(estimates(a[triad]), ref) - normalised(estimates(b[triad]), ref)).max()
            check(d < 1e-10, "euler %s %s: same as the quaternion form (max diff %.2g)" % (method, triad, d))
    # The vector method also recovers the full M (noise-free, exact attitudes): 1e-9.
    v = solve(pq, "--latitude", str(LAT), "--gravity", repr(G), "--method", "vector")
    for triad in ("accelerometer", "gyroscope"):
        Mv = np.array(v[triad]["misalignment"])
        d = np.abs(Mv - truth[triad]["M"]).max()
        check(d < 1e-9, "vector %s: misalignment = M within 1e-9 (%.2g)" % (triad, d))


# ---------------------------------------------------------------------------------------------
def case_errors(tmp):
    """(e) Bad input: exit 1 with FILE:LINE and the column; usage errors: exit 2."""
    rng = np.random.default_rng(5)
    truth = gp.paper_truth(rng, G)
    rows = [gp.static_row(gp.random_quaternion(rng), truth, G, LAT) for _ in range(12)]
    good = os.path.join(tmp, "good.csv")
    cols = gp.write_csv(good, rows, extra_column=False)
    with open(good) as f:
        lines = f.read().splitlines()

    def variant(name, new_lines):
        p = os.path.join(tmp, name)
        with open(p, "w") as f:
            f.write("\n".join(new_lines) + "\n")
        return p

    # A malformed number in data row 5 (file line 6), column acc_y.
    bad = list(lines)
    cells = bad[5].split(",")
    cells[cols.index("acc_y")] = "9.8.1"
    bad[5] = ",".join(cells)
    p = variant("badnum.csv", bad)
    rc, out, err = run(["solve", p, "--latitude", str(LAT)])
    check(rc == 1, "malformed number: exit 1 (got %d)" % rc)
    check((p + ":6") in err and "acc_y" in err and len(err.strip().splitlines()) == 1,
          "malformed number: one line naming %s:6 and acc_y (%r)" % (p, err.strip()))
    # A missing required column.
    drop = cols.index("gyro_z")
    p = variant("nocol.csv", [",".join(c for i, c in enumerate(l.split(",")) if i != drop) for l in lines])
    rc, _, err = run(["solve", p, "--latitude", str(LAT)])
    check(rc == 1 and "gyro_z" in err and p in err, "missing gyro_z column: exit 1 naming it (%r)" % err.strip())
    # A row with too few fields.
    short = list(lines)
    short[3] = ",".join(short[3].split(",")[:-2])
    p = variant("short.csv", short)
    rc, _, err = run(["solve", p])
    check(rc == 1 and (p + ":4") in err, "short row: exit 1 naming line 4 (%r)" % err.strip())
    # --attitude commanded without qw_cmd columns is bad input.
    rc, _, err = run(["solve", good, "--attitude", "commanded"])
    check(rc == 1 and "qw_cmd" in err, "--attitude commanded without qw_cmd: exit 1 (%r)" % err.strip())
    # Accepted variants: samples written as whole floats (numpy's habit), a UTF-8 BOM, '#'
    # comment lines and blank lines.
    p = variant("floatsamples.csv", ["# written by hand", lines[0] + ",samples", ""] +
                [l + ",%s" % ("1e3" if i % 2 else "1000.0") for i, l in enumerate(lines[1:])])
    rc, _, err = run(["solve", p, "--latitude", str(LAT)])
    check(rc == 0, "samples as 1e3 / 1000.0, comment and blank lines: accepted (%r)" % err.strip())
    p = variant("bom.csv", ["\ufeff" + lines[0]] + lines[1:])
    rc, _, err = run(["solve", p, "--latitude", str(LAT)])
    check(rc == 0, "UTF-8 byte-order mark before the header: accepted (%r)" % err.strip())
    # A file that does not exist.
    rc, _, err = run(["solve", os.path.join(tmp, "nope.csv")])
    check(rc == 1 and "nope.csv" in err, "missing file: exit 1 naming it")
    # Usage errors.
    for args, what in ((["solve"], "no positions file"),
                       (["solve", good, "--method", "cubic"], "unknown method"),
                       (["solve", good, "--attitude", "sideways"], "unknown attitude"),
                       (["solve", good, "--latitude", "north"], "non-numeric latitude"),
                       (["solve", good, "--latitude", "91"], "latitude out of range"),
                       (["solve", good, "--frobnicate"], "unknown option")):
        rc, _, _ = run(args)
        check(rc == 2, "usage error (%s): exit 2 (got %d)" % (what, rc))


# ---------------------------------------------------------------------------------------------
def case_gravity_latitude(tmp):
    """Without --gravity, g is WGS-84 normal gravity at --latitude (Somigliana, written here
    independently): agreement to 1e-9 m/s^2. Commanded attitudes: --attitude commanded
    regresses on qw_cmd..qz_cmd. With ~0.05 deg (8.7e-4 rad) of attitude error per position
    the linear estimate moves by about that angle times the parameters (~1e-3): ~1e-6, the
    paper's sensitivity (eq. 8), so the check is 1e-7 < change < 1e-4; the nonlinear one does
    not move at all (attitude-free: identical to 1e-9)."""
    rng = np.random.default_rng(8)
    truth = gp.paper_truth(rng, G)
    rows, cmd = [], []
    for _ in range(24):
        q = gp.random_quaternion(rng)
        rows.append(gp.static_row(q, truth, G, LAT))
        qc = q + rng.normal(size=4) * np.radians(0.05) / 2  # ~0.05 deg of attitude error
        cmd.append(qc / np.linalg.norm(qc))
    path = os.path.join(tmp, "cmd.csv")
    gp.write_csv(path, rows, commanded=cmd)
    r = solve(path, "--latitude", str(LAT))
    check(abs(r["site"]["gravity_mps2"] - gp.somigliana(LAT)) < 1e-9,
          "no --gravity: g = WGS-84 normal gravity (%.9f vs %.9f)" % (r["site"]["gravity_mps2"], gp.somigliana(LAT)))
    for method in ("nonlinear", "linear"):
        e = solve(path, "--latitude", str(LAT), "--gravity", repr(G), "--method", method)
        c = solve(path, "--latitude", str(LAT), "--gravity", repr(G), "--method", method, "--attitude", "commanded")
        check(c["angles"] == "commanded" and e["angles"] == "encoder", "%s: result.json names the angles" % method)
        d = np.abs(normalised(estimates(e["accelerometer"]), G) - normalised(estimates(c["accelerometer"]), G)).max()
        if method == "nonlinear":
            check(d < 1e-9, "nonlinear: commanded and encoder angles give the same estimate (%.2g)" % d)
        else:
            check(1e-7 < d < 1e-4, "linear: commanded angles off by 0.05 deg move the estimate (%.2g)" % d)


# ---------------------------------------------------------------------------------------------
def case_single_triad(tmp):
    """Issue 14 item 1: a positions.csv with one triad's columns only (docs/formats.md). Noise-free,
    parameters 1e-4..1e-3: the present triad within 1e-9 of the exact truth (as in
    paper_noise_free: rounding of the 17-digit CSV only), the absent one
    {"identifiable": false, "reason": "no ... columns ..."}, exit 0. A column is an error only
    where it is needed, and a bad cell in such a file is reported FILE:LINE: column."""
    rng = np.random.default_rng(14)
    truth = gp.paper_truth(rng, G)
    static = [gp.static_row(gp.random_quaternion(rng), truth, G, LAT) for _ in range(24)]
    spins = []
    for _ in range(24):
        q = gp.random_quaternion(rng)
        spin = rng.normal(size=3)
        spins.append(gp.rate_row(q, spin * rng.uniform(0.3, 1.5) / np.linalg.norm(spin), truth, G, LAT))
    absent_name = {"accelerometer": "gyroscope", "gyroscope": "accelerometer"}
    files = {
        # accelerometer only: static rows, and rate rows without any rate_* column (the
        # accelerometer does not use rate rows, so the rate is not needed)
        "accelerometer": (static + spins, ("acc",), False),
        # gyroscope only: rate steps and static rows (the noise-free static rows state no
        # noise and are left out next to rate rows; the rate rows alone resolve all nine)
        "gyroscope": (static + spins, ("gyro",), True),
    }
    for triad, (rows, triads, rate_columns) in files.items():
        path = os.path.join(tmp, "only_%s.csv" % triad)
        cols = gp.write_csv(path, rows, shuffle_rng=rng, triads=triads, rate_columns=rate_columns)
        check(not any(c.startswith("gyro" if triad == "accelerometer" else "acc") for c in cols),
              "only %s: the file has no column of the other triad" % triad)
        rc, out, err = run(["solve", path, "--latitude", str(LAT), "--gravity", repr(G), "--json", "-"])
        check(rc == 0, "only %s: exit 0 (got %d: %s)" % (triad, rc, err.strip()))
        if rc != 0:
            continue
        res = json.loads(out)
        ref = G if triad == "accelerometer" else gp.EARTH_RATE
        exact, _ = gp.exact_parameters(truth[triad]["M"], truth[triad]["B"])
        t = res[triad]
        check(t.get("rank") == 9, "only %s: rank 9 (got %s)" % (triad, t.get("rank")))
        if t.get("rank") == 9:
            err_max = np.abs(normalised(estimates(t), ref) - normalised(exact, ref)).max()
            check(err_max < 1e-9, "only %s: within 1e-9 of the exact truth (%.2g)" % (triad, err_max))
        other = res[absent_name[triad]]
        reason = other.get("reason", "")
        check(other.get("identifiable") is False and "columns" in reason and reason.startswith("no "),
              "only %s: %s is {identifiable: false, reason: 'no ... columns'} (%s)"
              % (triad, absent_name[triad], other))
        # The readable table says the same, and the linear and vector methods accept the file too.
        rc, out, _ = run(["solve", path, "--latitude", str(LAT), "--gravity", repr(G)])
        check(rc == 0 and "not identifiable: no" in out, "only %s: the table names the absent triad" % triad)
        for method in ("linear", "vector"):
            rc, _, err = run(["solve", path, "--latitude", str(LAT), "--method", method])
            check(rc == 0, "only %s, --method %s: exit 0 (%s)" % (triad, method, err.strip()))

    # A malformed number in such a file is reported, not hidden behind a header refusal.
    path = os.path.join(tmp, "acc_only_bad.csv")
    cols = gp.write_csv(path, static, triads=("acc",), extra_column=False)
    with open(path) as f:
        lines = f.read().splitlines()
    cells = lines[7].split(",")
    cells[cols.index("acc_y")] = "9.8.1"
    lines[7] = ",".join(cells)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    rc, _, err = run(["solve", path, "--gravity", repr(G)])
    check(rc == 1 and (path + ":8: acc_y:") in err and len(err.strip().splitlines()) == 1,
          "accelerometer-only file, bad number: exit 1 naming %s:8: acc_y (%r)" % (path, err.strip()))
    path = os.path.join(tmp, "gyro_only_bad.csv")
    cols = gp.write_csv(path, static + spins, triads=("gyro",), extra_column=False)
    with open(path) as f:
        lines = f.read().splitlines()
    cells = lines[30].split(",")
    cells[cols.index("gyro_z")] = "1e-5e"
    lines[30] = ",".join(cells)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    rc, _, err = run(["solve", path, "--latitude", str(LAT)])
    check(rc == 1 and (path + ":31: gyro_z:") in err,
          "gyroscope-only file, bad number: exit 1 naming %s:31: gyro_z (%r)" % (path, err.strip()))
    # Needed columns stay required: rate steps of a gyroscope file need rate_*, and a file
    # with the means of neither triad is refused at its header.
    path = os.path.join(tmp, "gyro_no_rate.csv")
    gp.write_csv(path, static + spins, triads=("gyro",), rate_columns=False)
    rc, _, err = run(["solve", path, "--latitude", str(LAT)])
    check(rc == 1 and (path + ":26: rate_x:") in err,
          "gyroscope file with rate steps but no rate_*: exit 1 naming line 26, rate_x (%r)" % err.strip())
    path = os.path.join(tmp, "no_triad.csv")
    gp.write_csv(path, static, triads=())
    rc, _, err = run(["solve", path])
    check(rc == 1 and (path + ":1: acc_x:") in err,
          "a file with neither triad: exit 1 naming the header (%r)" % err.strip())


CASES = {"paper_noise_free": case_paper_noise_free, "mems_noisy": case_mems_noisy,
         "six_positions": case_six_positions, "euler_form": case_euler_form, "errors": case_errors,
         "gravity_latitude": case_gravity_latitude, "single_triad": case_single_triad}


def main(argv):
    global STANDCAL
    if not argv:
        print(__doc__)
        return 2
    STANDCAL = argv[0]
    names = argv[1:] or list(CASES)
    with tempfile.TemporaryDirectory(prefix="standcal-solve-") as tmp:
        for n in names:
            print("== %s" % n)
            CASES[n](tmp)
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
