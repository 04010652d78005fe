#!/usr/bin/python3
"""The lab database (docs/lab-database.md) against a real PostgreSQL: a private cluster per
case (initdb in a temporary directory as the postgres user, a free loopback port, its unix
socket in that directory), the real standd and sim_stand (tests/daemon/e2e_standd.py's
helpers), and standcal history.

    e2e_lab_database.py --standd B/daemon/standd --sim B/sim_stand/sim_stand \
        --standcal B/tools/standcal --source SRC CASE

Cases:
  two_stands_outage  two sim_stands, two standd, one database; the database is stopped for
                     at least 10 s while sessions finish (done and aborted) and started again:
                     every finished session is in calstand_sessions exactly once with its
                     positions, its result's accelerometer.bias[0] is the daemon's /result's,
                     and standcal history --dut lists the DUT's sessions, oldest first
  wrong_password     the database refuses standd's password: the session is unaffected,
                     /v1/stand and /metrics show the error and the outbox depth; with the
                     right password in the file the session arrives without a restart
  old_schema         a database at schema version 1 (written here from the first schema) is
                     migrated to the current one; its rows stay
  restart_resumes    a session that finished while the database was down is delivered by the
                     next standd after a restart (the outbox is in standd.db); the same
                     message sent again leaves the session once in the table
  bad_config         a DSN libpq refuses, a password file others may read: located errors
  black_hole         a server that accepts and never answers: the session and the API are
                     unaffected, the error says timed out, SIGTERM during a 60 s connect exits
                     at once

Needs root (initdb runs as the postgres user); exits 77 (skipped) without root or PostgreSQL.
"""

import argparse
import glob
import json
import os
import shutil
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
import e2e_standd as e2e  # noqa: E402

ARGS = None
PASSWORD = "lab-secret-1"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def pg_bin(name):
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/" + name))
    return found[-1] if found else None


class Cluster:
    """A private PostgreSQL cluster owned by the postgres user, in its own temporary directory
    (the tests' directories are root's and closed to others)."""

    def __init__(self):
        self.dir = tempfile.mkdtemp(prefix="calstand-pg-")
        os.chmod(self.dir, 0o755)
        shutil.chown(self.dir, "postgres", "postgres")
        self.data = os.path.join(self.dir, "data")
        self.port = free_port()
        self.log = os.path.join(self.dir, "postgres.log")
        self.as_postgres([pg_bin("initdb"), "-D", self.data, "-U", "postgres", "--auth-local=trust",
                          "--auth-host=scram-sha-256", "-E", "UTF8", "--no-sync"])
        self.start()
        self.sql("CREATE ROLE standd LOGIN PASSWORD '%s';" % PASSWORD, db="postgres")
        self.sql("CREATE DATABASE calstand OWNER standd;", db="postgres")

    def as_postgres(self, cmd):
        r = subprocess.run(["runuser", "-u", "postgres", "--"] + cmd, capture_output=True, text=True,
                           cwd=self.dir, timeout=120)
        assert r.returncode == 0, (cmd, r.stdout, r.stderr)
        return r.stdout

    def start(self):
        self.as_postgres([pg_bin("pg_ctl"), "-D", self.data, "-l", self.log, "-w", "-t", "60", "-o",
                          "-p %d -k %s -c listen_addresses=127.0.0.1 -c fsync=off" % (self.port, self.dir),
                          "start"])

    def stop(self):
        self.as_postgres([pg_bin("pg_ctl"), "-D", self.data, "-m", "fast", "-w", "stop"])

    def sql(self, text, db="calstand"):
        """Rows of a query as lists of strings (psql -At, over the unix socket, as postgres)."""
        r = subprocess.run(["psql", "-X", "-q", "-v", "ON_ERROR_STOP=1", "-h", self.dir, "-p", str(self.port),
                            "-U", "postgres", "-d", db, "-At", "-F", "\t", "-c", text],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, (text, r.stderr)
        return [line.split("\t") for line in r.stdout.splitlines() if line]

    def dsn(self):
        return "postgresql://standd@127.0.0.1:%d/calstand" % self.port

    def close(self):
        try:
            self.stop()
        except AssertionError:
            pass
        shutil.rmtree(self.dir, ignore_errors=True)


class Stand:
    """One stand computer: sim_stand and standd with [lab], in its own directory."""

    def __init__(self, root, name, cluster, password=PASSWORD, lab_extra=""):
        self.name = name
        self.tmp = os.path.join(root, name)
        os.makedirs(os.path.join(self.tmp, "plans"))
        self.password_file = os.path.join(self.tmp, "lab-password")
        self.set_password(password)
        text = e2e.sim_text({"station": '"%s"' % name}, tmp=self.tmp)
        text += '\n[lab]\ndatabase = "%s"\npassword_file = "%s"\n%s' % (
            cluster.dsn(), self.password_file, lab_extra)
        self.sim = e2e.Sim(text, tmp=self.tmp)
        self.config = self.sim.standd_config()
        self.plan = e2e.static_plan("quick-lab", dwell_s=0.5, settle_s=0.3, tmp=self.tmp)
        self.st = None
        self.start()

    def set_password(self, password):
        with open(self.password_file, "w") as f:
            f.write(password + "\n")
        os.chmod(self.password_file, 0o600)

    def start(self):
        self.st = e2e.Standd(self.config, tmp=self.tmp)

    def create(self, dut):
        return e2e.create(self.st, self.plan, dut=dut)

    def lab(self):
        code, body = self.st.api("GET", "/v1/stand")
        assert code == 200, (code, body)
        return body["lab"]

    def metrics(self):
        out = subprocess.run(["curl", "-s", "-m", "10", "--unix-socket", self.st.sock,
                              "http://localhost/metrics"], capture_output=True, text=True).stdout
        return out

    def result(self, sid):
        code, body = self.st.api("GET", "/v1/sessions/%s/result" % sid)
        assert code == 200, (code, body)
        return body

    def close(self):
        if self.st and self.st.proc.poll() is None:
            rc, dt = self.st.terminate()
            assert rc == 0 and dt < 5, ("standd stop", self.name, rc, dt)
        self.sim.stop()


def wait_for(pred, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(0.25)
    raise AssertionError("timeout (%d s) waiting for %s" % (timeout_s, what))


def rows_of(cluster, sid):
    return cluster.sql("SELECT count(*) FROM calstand_sessions WHERE id = '%s';" % sid)[0][0]


def check_delivered(cluster, stand, sid, steps):
    """In the table exactly once, with the daemon's state, result and positions."""
    s = stand.st.session(sid)
    rows = cluster.sql("SELECT station, dut, state, outcome, result->'accelerometer'->'bias'->0, "
                       "software_version, config_hash, record->>'outcome' FROM calstand_sessions "
                       "WHERE id = '%s';" % sid)
    assert len(rows) == 1, (sid, rows)
    station, dut, state, outcome, bias0, version, config_hash, record_outcome = rows[0]
    assert station == stand.name and dut == s["dut"] and state == s["state"], (rows, s)
    assert version and len(config_hash) == 64, rows
    positions = int(cluster.sql("SELECT count(*) FROM calstand_positions WHERE session_id = '%s';" % sid)[0][0])
    assert positions == s["step"], (sid, positions, s["step"])
    if s["state"] == "done":
        daemon_bias0 = stand.result(sid)["accelerometer"]["bias"][0]
        assert float(bias0) == daemon_bias0, (sid, bias0, daemon_bias0)
        assert outcome in ("pass", "fail") and outcome == record_outcome, rows
        assert positions == steps
        print("  %s %s: done, bias[0] %s = the daemon's, %d positions" % (stand.name, sid, bias0, positions))
    else:
        assert outcome == "aborted" and bias0 == "", rows
        print("  %s %s: %s, %d positions" % (stand.name, sid, s["state"], positions))


# ---------------------------------------------------------------- cases

def case_two_stands_outage(root, cluster):
    a = Stand(root, "stand-a", cluster)
    b = Stand(root, "stand-b", cluster)
    try:
        steps = 12
        # Round 1, the database up.
        first = [(a, a.create("IMU-A")), (b, b.create("IMU-B"))]
        for stand, sid in first:
            assert stand.st.wait_end(sid)["state"] == "done"
        for stand, sid in first:
            wait_for(lambda: stand.lab()["outbox_depth"] == 0, 60, "round 1 delivered")
        # Round 2: the database goes down while the sessions run and finish.
        second = [(a, a.create("IMU-A")), (b, b.create("IMU-B"))]
        aborted = None
        for stand, sid in second:
            stand.st.wait(sid, lambda s: s["step"] >= 9, 120, "three quarters of the steps")
        t_down = time.monotonic()
        cluster.stop()
        print("  database stopped")
        for stand, sid in second:
            assert stand.st.wait_end(sid)["state"] == "done"
        # An aborted session on stand b during the outage as well.
        aborted = b.create("IMU-C")
        b.st.wait(aborted, lambda s: s["step"] >= 1, 60, "a first step")
        code, _ = b.st.api("POST", "/v1/sessions/%s/abort" % aborted)
        assert code == 202, code
        assert b.st.wait_end(aborted)["state"] == "aborted"
        wait_for(lambda: a.lab()["last_error"] and b.lab()["last_error"], 60, "the error shown")
        assert a.lab()["outbox_depth"] == 1 and b.lab()["outbox_depth"] == 2, (a.lab(), b.lab())
        assert 'standd_lab_outbox_depth 2' in b.metrics()
        assert 'standd_lab_last_error{error=' in b.metrics()
        print("  during the outage: a %s" % json.dumps(a.lab()))
        time.sleep(max(0.0, 10.0 - (time.monotonic() - t_down)))
        cluster.start()
        t_up = time.monotonic()
        print("  database started after %.1f s down" % (t_up - t_down))
        wait_for(lambda: a.lab()["outbox_depth"] == 0 and b.lab()["outbox_depth"] == 0, 60,
                 "the outboxes empty after the database came back")
        dt = time.monotonic() - t_up
        print("  every session delivered %.1f s after the database came back" % dt)
        assert dt < 60, dt
        assert a.lab()["last_error"] is None and b.lab()["connected"], (a.lab(), b.lab())
        everything = first + second + [(b, aborted)]
        total = int(cluster.sql("SELECT count(*) FROM calstand_sessions;")[0][0])
        assert total == len(everything), (total, len(everything))
        for stand, sid in everything:
            check_delivered(cluster, stand, sid, steps)
        # standcal history of IMU-A: its two sessions, oldest first.
        pgpass = os.path.join(root, "pgpass")
        with open(pgpass, "w") as f:
            f.write("127.0.0.1:%d:calstand:standd:%s\n" % (cluster.port, PASSWORD))
        os.chmod(pgpass, 0o600)
        env = dict(os.environ, PGPASSFILE=pgpass)
        svg = os.path.join(root, "drift.svg")
        r = subprocess.run([ARGS.standcal, "history", "--db", cluster.dsn(), "--dut", "IMU-A", "--json",
                            "--svg", svg], capture_output=True, text=True, env=env, timeout=60)
        assert r.returncode == 0, (r.returncode, r.stderr)
        doc = json.loads(r.stdout)
        ids = [s["id"] for s in doc["sessions"]]
        assert ids == [first[0][1], second[0][1]], (ids, first, second)
        for s in doc["sessions"]:
            assert set(s) == {"id", "station", "dut", "plan", "outcome", "started", "ended",
                              "accelerometer", "gyroscope"}, s
            assert s["dut"] == "IMU-A" and s["station"] == "stand-a"
            assert s["accelerometer"]["bias"][0] == a.result(s["id"])["accelerometer"]["bias"][0]
            assert s["accelerometer"]["sigma"]["bias"][0] > 0
        with open(svg, encoding="utf-8") as f:
            text = f.read()
        assert text.count('class="series"') >= 9 and "accelerometer bias" in text, text[:400]
        r = subprocess.run([ARGS.standcal, "history", "--db", cluster.dsn(), "--station", "stand-b"],
                           capture_output=True, text=True, env=env, timeout=60)
        assert r.returncode == 0 and "3 sessions" in r.stdout and "±" in r.stdout, (r.stdout, r.stderr)
        print("  standcal history --dut IMU-A: %s" % ids)
    finally:
        a.close()
        b.close()


def case_wrong_password(root, cluster):
    a = Stand(root, "stand-a", cluster, password="not-the-password")
    try:
        sid = a.create("IMU-A")
        s = a.st.wait_end(sid)
        assert s["state"] == "done", s
        assert a.result(sid)["accelerometer"]["bias"][0] is not None
        lab = wait_for(lambda: (lambda l: l if l["last_error"] else None)(a.lab()), 30, "the error")
        assert "password authentication failed" in lab["last_error"], lab
        assert lab["outbox_depth"] == 1 and not lab["connected"], lab
        m = a.metrics()
        assert "standd_lab_outbox_depth 1" in m, m
        assert 'standd_lab_last_error{error="' in m and "password authentication failed" in m, m
        print("  refused: %s" % lab["last_error"])
        # Never connected: not even the schema was created.
        assert cluster.sql("SELECT to_regclass('calstand_sessions') IS NULL;") == [["t"]]
        # The right password in the file: the sender reads it at its next connect.
        a.set_password(PASSWORD)
        wait_for(lambda: a.lab()["outbox_depth"] == 0, 60, "delivery with the right password")
        assert rows_of(cluster, sid) == "1"
        print("  delivered after the password file was corrected, no restart")
    finally:
        a.close()


V1_SCHEMA = """
CREATE TABLE schema_version (version integer NOT NULL);
INSERT INTO schema_version VALUES (1);
CREATE TABLE calstand_sessions (id text PRIMARY KEY, station text NOT NULL, dut text, plan text,
  label text, outcome text, state text NOT NULL, started timestamptz, ended timestamptz,
  result jsonb, record jsonb);
CREATE TABLE calstand_positions (
  session_id text NOT NULL REFERENCES calstand_sessions (id) ON DELETE CASCADE,
  "index" integer NOT NULL, kind text NOT NULL, t_start_s double precision,
  t_end_s double precision, samples integer, cmd_deg jsonb, enc_deg jsonb,
  qw double precision, qx double precision, qy double precision, qz double precision,
  acc_x_mps2 double precision, acc_y_mps2 double precision, acc_z_mps2 double precision,
  gyro_x_radps double precision, gyro_y_radps double precision, gyro_z_radps double precision,
  acc_std_x_mps2 double precision, acc_std_y_mps2 double precision, acc_std_z_mps2 double precision,
  gyro_std_x_radps double precision, gyro_std_y_radps double precision, gyro_std_z_radps double precision,
  rate_x_radps double precision, rate_y_radps double precision, rate_z_radps double precision,
  PRIMARY KEY (session_id, "index"));
INSERT INTO calstand_sessions (id, station, dut, state, outcome, started)
  VALUES ('20250101T000000Z-00000001', 'stand-old', 'IMU-A', 'done', 'pass', '2025-01-01T00:00:00Z');
ALTER TABLE calstand_sessions OWNER TO standd;
ALTER TABLE calstand_positions OWNER TO standd;
ALTER TABLE schema_version OWNER TO standd;
"""


def case_old_schema(root, cluster):
    cluster.sql(V1_SCHEMA)
    a = Stand(root, "stand-a", cluster)
    try:
        sid = a.create("IMU-A")
        assert a.st.wait_end(sid)["state"] == "done"
        wait_for(lambda: a.lab()["outbox_depth"] == 0, 60, "delivery")
        assert cluster.sql("SELECT version FROM schema_version;") == [["2"]]
        cols = [r[0] for r in cluster.sql(
            "SELECT column_name FROM information_schema.columns WHERE table_name = 'calstand_sessions';")]
        assert "software_version" in cols and "config_hash" in cols, cols
        assert rows_of(cluster, "20250101T000000Z-00000001") == "1"
        check_delivered(cluster, a, sid, 12)
        print("  schema 1 migrated to 2, the old row kept")
    finally:
        a.close()


def outbox_rows(stand):
    db = sqlite3.connect(os.path.join(stand.tmp, "state", "standd.db"))
    try:
        return db.execute("SELECT session_id, payload FROM lab_outbox ORDER BY seq").fetchall()
    finally:
        db.close()


def case_restart_resumes(root, cluster):
    """Also the wire's "at least once": the same message delivered a second time (as after a
    crash between the COMMIT and the outbox's remove) leaves the session once in the table."""
    a = Stand(root, "stand-a", cluster)
    try:
        cluster.stop()
        sid = a.create("IMU-A")
        assert a.st.wait_end(sid)["state"] == "done"
        wait_for(lambda: a.lab()["last_error"], 30, "the error")
        assert a.lab()["outbox_depth"] == 1
        rc, dt = a.st.terminate()
        assert rc == 0 and dt < 5, (rc, dt)  # a database that is down does not hold up the exit
        waiting = outbox_rows(a)
        assert [r[0] for r in waiting] == [sid], waiting
        cluster.start()
        a.start()
        wait_for(lambda: a.lab()["outbox_depth"] == 0, 60, "delivery after the restart")
        check_delivered(cluster, a, sid, 12)
        print("  delivered by the restarted standd")
        # The message once more, as a crash after the COMMIT would leave it.
        rc, _ = a.st.terminate()
        assert rc == 0
        db = sqlite3.connect(os.path.join(a.tmp, "state", "standd.db"))
        db.execute("INSERT INTO lab_outbox (session_id, payload) VALUES (?, ?)", waiting[0])
        db.commit()
        db.close()
        a.start()
        wait_for(lambda: a.lab()["delivered"] == 1 and a.lab()["outbox_depth"] == 0, 60,
                 "the second delivery")
        check_delivered(cluster, a, sid, 12)
        print("  sent twice, in the table once")
    finally:
        a.close()


def case_black_hole(root, cluster):
    """A "database" that accepts the connection and never answers (the worst kind of slow):
    sessions and the API carry on, the error says timed out, and SIGTERM is not held up by a
    connect that may wait 60 s."""
    hole = socket.socket()
    hole.bind(("127.0.0.1", 0))
    hole.listen(16)  # never accepted: the kernel completes the handshake, nobody speaks
    port = hole.getsockname()[1]

    class Hole:
        def dsn(self):
            return "postgresql://standd@127.0.0.1:%d/calstand" % port

    a = Stand(root, "stand-a", Hole(), lab_extra="connect_timeout_s = 3\n")
    try:
        sid = a.create("IMU-A")
        worst = 0.0
        while a.st.session(sid)["state"] not in ("done", "failed", "aborted"):
            t0 = time.monotonic()
            a.lab()
            worst = max(worst, time.monotonic() - t0)
            time.sleep(0.5)
        assert a.st.session(sid)["state"] == "done"
        lab = wait_for(lambda: (lambda l: l if l["last_error"] else None)(a.lab()), 30, "the error")
        assert "timed out" in lab["last_error"] and lab["outbox_depth"] == 1, lab
        print("  session done, /v1/stand answered within %.3f s throughout; %s" % (worst, lab["last_error"]))
        # The next connect is under way (3 s each, 1..30 s apart): stop standd in the middle.
        with open(a.config) as f:
            text = f.read()
        a.st.terminate()
        a.config = e2e.write(a.config, text.replace("connect_timeout_s = 3", "connect_timeout_s = 60"))
        a.start()
        time.sleep(2)  # the sender is inside its 60 s connect now
        rc, dt = a.st.terminate()
        assert rc == 0 and dt < 5, (rc, dt)
        print("  SIGTERM during a connect to it: exit 0 after %.2f s" % dt)
        assert [r[0] for r in outbox_rows(a)] == [sid]
    finally:
        a.close()
        hole.close()


def case_bad_config(root, cluster):
    """A DSN libpq refuses and a password file others can read stop standd at its start with
    FILE:LINE: key: what, before it touches the stand."""
    tmp = os.path.join(root, "bad")
    os.makedirs(os.path.join(tmp, "plans"))
    loose = e2e.write(os.path.join(tmp, "lab-password"), PASSWORD + "\n")
    os.chmod(loose, 0o644)
    base = e2e.sim_text(tmp=tmp)
    line = base.count("\n") + 3  # the database line of the [lab] appended below
    cases = [('database = "postgresql://standd@127.0.0.1/calstand?frobnicate=1"\n',
              "standd.toml:%d: lab.database: invalid URI query parameter" % line),
             ('database = "%s"\npassword_file = "%s"\n' % (cluster.dsn(), loose),
              "standd.toml:%d: lab.password_file: token file %s has mode 0644" % (line + 1, loose))]
    for lab, expect in cases:
        config = e2e.write(os.path.join(tmp, "standd.toml"), base + "\n[lab]\n" + lab)
        r = subprocess.run([ARGS.standd, "--config", config], capture_output=True, text=True, timeout=30)
        out = r.stdout + r.stderr
        assert r.returncode == 1 and expect in out, (r.returncode, expect, out)
        print("  %s" % out.strip().splitlines()[-1])


def main():
    global ARGS
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--sim", required=True)
    p.add_argument("--standcal", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("case")
    ARGS = p.parse_args()
    e2e.ARGS = ARGS
    if os.geteuid() != 0 or not pg_bin("initdb") or shutil.which("runuser") is None:
        print("skipped: needs root, runuser and PostgreSQL's initdb (scripts/deps installs postgresql)")
        sys.exit(77)
    with tempfile.TemporaryDirectory(prefix="calstand-lab-") as root:
        e2e.TMP = root
        cluster = Cluster()
        try:
            globals()["case_" + ARGS.case](root, cluster)
        except BaseException:
            with open(cluster.log, errors="replace") as f:
                print("postgres.log (tail):\n" + f.read()[-2000:])
            for log in glob.glob(os.path.join(root, "*", "standd.log")):
                with open(log, errors="replace") as f:
                    print("%s (tail):\n%s" % (log, f.read()[-3000:]))
            raise
        finally:
            cluster.close()
    print("ok", ARGS.case)


if __name__ == "__main__":
    main()
