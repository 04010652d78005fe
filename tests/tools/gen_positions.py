#!/usr/bin/python3
"""Independent generator of positions.csv (docs/calibration.md, docs/formats.md), numpy only, no project code.

Written from the contract alone so that `standcal solve` is checked against data it did not
make itself:
  - A (ENU -> body) from the quaternion (a, b, c, d) exactly as docs/calibration.md / the paper writes it;
  - Euler-Krylov alpha, beta, gamma -> (a, b, c, d) by the paper's half-angle formulas,
    cross-checked here against A = (R_y(gamma) R_x(beta) R_z(alpha))^T;
  - accelerometer at rest: y = (I + M) A [0, 0, +g] + B;
  - gyroscope at rest:     y = (I + M) A [0, W cos(phi), W sin(phi)] + B;
  - gyroscope on a rate step (spin s in body axes, Earth rate excluded):
        x = s + (w_e . s_hat) s_hat,  w_e = A [0, W cos(phi), W sin(phi)],
    the Earth-rate part across the spin axis averaging out over whole revolutions;
  - the scalar method's parameters: P = ((I+M)(I+M)^T)^(1/2), e_j = P_jj - 1,
    p_jk = 2 P_jk (exact), or e_j = M_jj, p_jk = M_jk + M_kj (first order).

Also usable from the shell: gen_positions.py OUT.csv [--seed N] [--rows N] [--mems]
[--latitude DEG] [--gravity G] writes a file and prints the truth as JSON.
"""

import json
import sys

import numpy as np

EARTH_RATE = 7.2921150e-5  # rad/s, docs/calibration.md
NAMES = ["bias.x", "bias.y", "bias.z", "scale_error.x", "scale_error.y", "scale_error.z",
         "nonorthogonality.xy", "nonorthogonality.xz", "nonorthogonality.yz"]


def dcm(q):
    """A(a, b, c, d), ENU -> body, exactly as docs/calibration.md (the paper's matrix)."""
    a, b, c, d = q
    return np.array([
        [a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c)],
        [2 * (b * c - a * d), a * a - b * b + c * c - d * d, 2 * (c * d + a * b)],
        [2 * (b * d + a * c), 2 * (c * d - a * b), a * a - b * b - c * c + d * d]])


def quat_from_euler_krylov(alpha, beta, gamma):
    """The paper's half-angle formulas (radians)."""
    ca, sa = np.cos(alpha / 2), np.sin(alpha / 2)
    cb, sb = np.cos(beta / 2), np.sin(beta / 2)
    cg, sg = np.cos(gamma / 2), np.sin(gamma / 2)
    return np.array([ca * cb * cg + sa * sb * sg,
                     ca * sb * cg + sa * cb * sg,
                     ca * cb * sg - sa * sb * cg,
                     sa * cb * cg - ca * sb * sg])


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def dcm_from_euler_krylov(alpha, beta, gamma):
    """docs/calibration.md's check: A = (R_y(gamma) R_x(beta) R_z(alpha))^T."""
    return (_ry(gamma) @ _rx(beta) @ _rz(alpha)).T


def random_quaternion(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def earth_rate_enu(lat_deg):
    phi = np.radians(lat_deg)
    return np.array([0.0, EARTH_RATE * np.cos(phi), EARTH_RATE * np.sin(phi)])


def somigliana(lat_deg):
    """WGS-84 normal gravity on the ellipsoid (height 0)."""
    s2 = np.sin(np.radians(lat_deg)) ** 2
    return 9.7803253359 * (1 + 0.00193185265241 * s2) / np.sqrt(1 - 0.00669437999013 * s2)


def sym_sqrt(S):
    w, V = np.linalg.eigh(S)
    return V @ np.diag(np.sqrt(w)) @ V.T


def exact_parameters(M, B):
    """The 9 numbers the exact nonlinear solution reports (docs/calibration.md), in NAMES order."""
    IM = np.eye(3) + M
    P = sym_sqrt(IM @ IM.T)
    return np.array([B[0], B[1], B[2], P[0, 0] - 1, P[1, 1] - 1, P[2, 2] - 1,
                     2 * P[0, 1], 2 * P[0, 2], 2 * P[1, 2]]), P


def first_order_parameters(M, B):
    """The paper's parameters: e_j = M_jj, p_jk = M_jk + M_kj."""
    return np.array([B[0], B[1], B[2], M[0, 0], M[1, 1], M[2, 2],
                     M[0, 1] + M[1, 0], M[0, 2] + M[2, 0], M[1, 2] + M[2, 1]])


def _signed(rng, lo, hi, shape):
    return rng.uniform(lo, hi, size=shape) * rng.choice([-1.0, 1.0], size=shape)


def paper_truth(rng, g):
    """Parameters of 1e-4 .. 1e-3 (the paper's magnitudes); biases as b = B/g, B/W."""
    t = {}
    for triad, ref in (("accelerometer", g), ("gyroscope", EARTH_RATE)):
        t[triad] = {"M": _signed(rng, 1e-4, 1e-3, (3, 3)), "B": _signed(rng, 1e-4, 1e-3, 3) * ref}
    return t


def mems_truth(rng):
    """MEMS-size errors: biases 0.05-0.12 m/s^2 and 0.01-0.02 rad/s, scale errors 1-2 %,
    axis misalignments (all six off-diagonal entries) 1-5 mrad."""
    t = {}
    for triad, blo, bhi in (("accelerometer", 0.05, 0.12), ("gyroscope", 0.01, 0.02)):
        M = _signed(rng, 1e-3, 5e-3, (3, 3))
        np.fill_diagonal(M, _signed(rng, 0.01, 0.02, 3))
        t[triad] = {"M": M, "B": _signed(rng, blo, bhi, 3)}
    return t


def static_row(q, truth, g, lat, rng=None, acc_std=None, gyro_std=None, samples=None):
    A = dcm(q)
    row = {"kind": "static", "q": q, "rate": np.zeros(3)}
    for triad, ref, std, key in (("accelerometer", A @ np.array([0.0, 0.0, g]), acc_std, "acc"),
                                 ("gyroscope", A @ earth_rate_enu(lat), gyro_std, "gyro")):
        y = (np.eye(3) + truth[triad]["M"]) @ ref + truth[triad]["B"]
        if std is not None:
            y = y + rng.normal(size=3) * std / np.sqrt(samples)
            row[key + "_std"] = np.full(3, std)
        row[key] = y
        row[key + "_ref"] = ref
    if samples is not None:
        row["samples"] = samples
    return row


def rate_reference(q, spin_body, lat):
    """Mean gyro reference on a rate step: table rate + Earth rate along the spin axis."""
    w_e = dcm(q) @ earth_rate_enu(lat)
    s_hat = spin_body / np.linalg.norm(spin_body)
    return spin_body + np.dot(w_e, s_hat) * s_hat


def rate_row(q, spin_body, truth, g, lat, rng=None, acc_std=None, gyro_std=None, samples=None):
    """A rate step: the gyroscope sees the spin; the accelerometer row is written (as a
    stand would: the mean specific force at the start attitude plus a made-up centripetal
    offset) but must not be used."""
    A = dcm(q)
    row = {"kind": "rate", "q": q, "rate": np.asarray(spin_body, dtype=float)}
    acc_ref = A @ np.array([0.0, 0.0, g])
    row["acc"] = (np.eye(3) + truth["accelerometer"]["M"]) @ acc_ref + truth["accelerometer"]["B"] + 0.3
    ref = rate_reference(q, row["rate"], lat)
    y = (np.eye(3) + truth["gyroscope"]["M"]) @ ref + truth["gyroscope"]["B"]
    if gyro_std is not None:
        y = y + rng.normal(size=3) * gyro_std / np.sqrt(samples)
        row["gyro_std"] = np.full(3, gyro_std)
        row["acc_std"] = np.full(3, acc_std)
    row["gyro"] = y
    row["gyro_ref"] = ref
    if samples is not None:
        row["samples"] = samples
    return row


def fmt(x):
    return repr(float(x))


def write_csv(path, rows, attitude="quaternion", shuffle_rng=None, extra_column=True,
              euler=None, commanded=None, triads=("acc", "gyro"), rate_columns=True):
    """Write rows as positions.csv. attitude: "quaternion" (qw..qz) or "euler"
    (alpha_deg, beta_deg, gamma_deg from `euler`, a list of (alpha, beta, gamma) in degrees).
    shuffle_rng: permute the columns; extra_column: add an unknown column the reader must
    ignore. commanded: optional list of commanded quaternions (qw_cmd..qz_cmd). triads: the
    triads whose means (and deviations) are written, ("acc",), ("gyro",) or both (docs/formats.md: one
    triad's columns alone are a valid file); rate_columns: write rate_x..rate_z."""
    cols = ["index", "kind", "t_start", "t_end"]
    has_samples = all("samples" in r for r in rows)
    has_std = all(all(t + "_std" in r for t in triads) for r in rows)
    if has_samples:
        cols.append("samples")
    cols += ["qw", "qx", "qy", "qz"] if attitude == "quaternion" else ["alpha_deg", "beta_deg", "gamma_deg"]
    if commanded is not None:
        cols += ["qw_cmd", "qx_cmd", "qy_cmd", "qz_cmd"]
    if rate_columns:
        cols += ["rate_x", "rate_y", "rate_z"]
    for t in triads:
        cols += [t + "_" + ax for ax in "xyz"]
    if has_std:
        for t in triads:
            cols += [t + "_std_" + ax for ax in "xyz"]
    if extra_column:
        cols.append("operator_note")
    if shuffle_rng is not None:
        cols = list(shuffle_rng.permutation(cols))
    lines = [",".join(cols)]
    for i, r in enumerate(rows):
        v = {"index": str(i), "kind": r["kind"], "t_start": fmt(10.0 * i), "t_end": fmt(10.0 * i + 8.0),
             "operator_note": "ok"}
        if has_samples:
            v["samples"] = str(int(r["samples"]))
        if attitude == "quaternion":
            for k, c in enumerate(["qw", "qx", "qy", "qz"]):
                v[c] = fmt(r["q"][k])
        else:
            for k, c in enumerate(["alpha_deg", "beta_deg", "gamma_deg"]):
                v[c] = fmt(euler[i][k])
        if commanded is not None:
            for k, c in enumerate(["qw_cmd", "qx_cmd", "qy_cmd", "qz_cmd"]):
                v[c] = fmt(commanded[i][k])
        for k, ax in enumerate("xyz"):
            v["rate_" + ax] = fmt(r["rate"][k])
            for t in triads:
                v[t + "_" + ax] = fmt(r[t][k])
                if has_std:
                    v[t + "_std_" + ax] = fmt(r[t + "_std"][k])
        lines.append(",".join(v[c] for c in cols))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return cols


def six_positions():
    """Body x, y, z up and down (rotations of 90/180 deg about the ENU axes)."""
    s = np.sqrt(0.5)
    # A maps ENU to body; 'body axis k up' means A[:, 2] = +-e_k.
    qs = [np.array([1.0, 0, 0, 0]),      # z up
          np.array([0.0, 1, 0, 0]),      # z down (180 deg about x)
          np.array([s, s, 0, 0]),        # 90 deg about x
          np.array([s, -s, 0, 0]),
          np.array([s, 0, s, 0]),        # 90 deg about y
          np.array([s, 0, -s, 0])]
    return qs


def main(argv):
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rows", type=int, default=24)
    ap.add_argument("--mems", action="store_true")
    ap.add_argument("--latitude", type=float, default=50.45)
    ap.add_argument("--gravity", type=float, default=9.81)
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    truth = mems_truth(rng) if a.mems else paper_truth(rng, a.gravity)
    rows = []
    for _ in range(a.rows):
        q = random_quaternion(rng)
        if a.mems:
            rows.append(static_row(q, truth, a.gravity, a.latitude, rng, 0.02, 0.005, 1000))
            spin = rng.normal(size=3)
            spin *= rng.uniform(0.3, 1.5) / np.linalg.norm(spin)
            rows.append(rate_row(q, spin, truth, a.gravity, a.latitude, rng, 0.02, 0.005, 1000))
        else:
            rows.append(static_row(q, truth, a.gravity, a.latitude))
    write_csv(a.out, rows)
    out = {}
    for triad in ("accelerometer", "gyroscope"):
        exact, _ = exact_parameters(truth[triad]["M"], truth[triad]["B"])
        out[triad] = dict(zip(NAMES, exact.tolist()))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main(sys.argv[1:])
