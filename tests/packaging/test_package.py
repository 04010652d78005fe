#!/usr/bin/python3
"""The Debian package and the install layout, from a built tree (configured with the default
/usr/local prefix, as the test tree is).

    test_package.py --build BUILD --source SRC --cmake CMAKE --cpack CPACK CASE

deb: `cpack -G DEB` into a temporary directory makes calstand_<version>_amd64.deb; its control
  data (Depends from dpkg-shlibdeps, conffiles, maintainer scripts), its files (the unit's
  ExecStart is an executable in the package, man pages, plans, sysusers/tmpfiles, completion,
  copyright, changelog) and lintian (no E: line) are checked.
install_prefix: `cmake --install BUILD --prefix P` writes a unit whose ExecStart is
  P/sbin/standd and the example configurations under P/etc/standd.
Exit 0 = pass, 77 = skipped (deb only: dpkg-deb or lintian not installed), anything else = a
failed check, with the reason.
"""

import argparse
import glob
import gzip
import os
import re
import shutil
import subprocess
import sys
import tempfile

ARGS = None
PROGRAMS = {"usr/sbin/standd": ("standd", 8), "usr/bin/standctl": ("standctl", 1),
            "usr/bin/standcal": ("standcal", 1), "usr/bin/sim_stand": ("sim_stand", 1)}


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    assert r.returncode == 0, "%s: exit %d\n%s\n%s" % (" ".join(cmd), r.returncode, r.stdout,
                                                       r.stderr)
    return r.stdout


def project_version():
    text = open(os.path.join(ARGS.build, "CPackConfig.cmake"), encoding="utf-8").read()
    m = re.search(r'^set\(CPACK_PACKAGE_VERSION "([^"]+)"\)', text, re.M)
    assert m, "no CPACK_PACKAGE_VERSION in CPackConfig.cmake"
    return m.group(1)


def exec_start(unit_text):
    m = re.search(r"^ExecStart=(\S+)(.*)$", unit_text, re.M)
    assert m, "no ExecStart in the unit:\n" + unit_text
    return m.group(1), m.group(2)


def build_deb(out):
    os.makedirs(out)
    run([ARGS.cpack, "-G", "DEB", "--config", os.path.join(ARGS.build, "CPackConfig.cmake"),
         "-B", out], cwd=out)
    debs = glob.glob(os.path.join(out, "*.deb"))
    assert len(debs) == 1, debs
    want = "calstand_%s_amd64.deb" % project_version()
    assert os.path.basename(debs[0]) == want, (debs[0], want)
    return debs[0]


def check_control(deb, control):
    info = run(["dpkg-deb", "-I", deb])
    depends = re.search(r"^ Depends: (.*)$", info, re.M)
    assert depends, "no Depends:\n" + info
    for lib in ("libmodbus5", "libserialport0", "libsystemd0", "libsqlite3-0", "libstdc++6",
                "libc6"):
        assert re.search(r"\b%s\b" % re.escape(lib), depends.group(1)), (lib, depends.group(1))
    assert re.search(r"^ Package: calstand$", info, re.M), info
    for script in ("postinst", "prerm", "postrm"):
        path = os.path.join(control, script)
        assert os.access(path, os.X_OK), script
        run(["sh", "-n", path])
    conffiles = open(os.path.join(control, "conffiles")).read().split()
    assert sorted(conffiles) == ["/etc/standd/sim.toml", "/etc/standd/standd.toml.example"], conffiles
    return conffiles


def check_files(root, conffiles):
    unit_path = os.path.join(root, "usr/lib/systemd/system/standd.service")
    unit = open(unit_path, encoding="utf-8").read()
    assert not re.search(r"@[A-Z_]+@", unit), "unfilled placeholder in the unit:\n" + unit
    binary, args = exec_start(unit)
    assert binary == "/usr/sbin/standd", binary
    in_pkg = os.path.join(root, binary.lstrip("/"))
    assert os.path.isfile(in_pkg) and os.access(in_pkg, os.X_OK), "ExecStart %s not in the package" % binary
    assert args.strip() == "--config /etc/standd/standd.toml", args
    assert "file:/usr/share/doc/calstand/operations.md" in unit
    assert os.path.isfile(os.path.join(root, "usr/share/doc/calstand/operations.md"))

    for rel, (name, section) in PROGRAMS.items():
        path = os.path.join(root, rel)
        assert os.access(path, os.X_OK), rel
        out = run([path, "--version"])
        assert re.match(r"^%s \d+\.\d+\.\d+( \(git [^)]+\))?\n$" % name, out), out
        page = os.path.join(root, "usr/share/man/man%d/%s.%d.gz" % (section, name, section))
        assert os.path.isfile(page), "no man page " + page
        text = gzip.open(page, "rt", encoding="utf-8", errors="replace").read()
        assert re.search(r'^\.TH "?%s"? "?%d"?' % (re.escape(name.upper()), section), text, re.M), \
            (page, text[:300])
        assert "\\-\\-help" in text or "--help" in text, page

    plans = sorted(os.path.basename(p) for p in glob.glob(os.path.join(ARGS.source, "plans/*.toml")))
    shipped = sorted(os.listdir(os.path.join(root, "usr/share/standd/plans")))
    assert plans and shipped == plans, (shipped, plans)
    # The daemon's default plans_dirs must name the directory the package fills.
    assert "/usr/share/standd/plans" in open(os.path.join(ARGS.source, "config/stand_config.hpp")).read()

    for c in conffiles:
        assert os.path.isfile(os.path.join(root, c.lstrip("/"))), c
    etc_files = sorted("/" + os.path.relpath(os.path.join(d, f), root)
                       for d, _, fs in os.walk(os.path.join(root, "etc")) for f in fs)
    assert etc_files == sorted(conffiles), ("files in /etc that are not conffiles", etc_files)

    for rel in ("usr/lib/sysusers.d/standd.conf", "usr/lib/tmpfiles.d/standd.conf",
                "usr/share/doc/calstand/copyright", "usr/share/doc/calstand/changelog.gz",
                "usr/share/lintian/overrides/calstand"):
        assert os.path.isfile(os.path.join(root, rel)), rel
    for prog in ("standctl", "standcal"):
        comp = os.path.join(root, "usr/share/bash-completion/completions", prog)
        assert os.path.isfile(comp), comp
        run(["bash", "-n", comp])
        assert re.search(r"^complete -F \S+ .*\b%s\b" % prog, open(comp).read(), re.M), comp


def check_lintian(deb):
    r = subprocess.run(["lintian", "--no-tag-display-limit", deb], capture_output=True, text=True)
    print(r.stdout, end="")
    errors = [line for line in r.stdout.splitlines() if line.startswith("E:")]
    assert not errors, "lintian errors:\n" + "\n".join(errors) + "\n" + r.stderr
    assert r.returncode in (0, 1), (r.returncode, r.stderr)  # 1: warnings only


def case_deb(tmp):
    # Without dpkg-deb or lintian there is no package to check: SKIP (77). The others the
    # package needs are a failure when missing: the package would be incomplete.
    absent = [t for t in ("dpkg-deb", "lintian") if not shutil.which(t)]
    if absent:
        print("SKIP: %s not installed (scripts/deps test)" % ", ".join(absent))
        sys.exit(77)
    for tool in ("dpkg-shlibdeps", "file", "help2man"):
        assert shutil.which(tool), "%s is missing (scripts/deps test)" % tool
    deb = build_deb(os.path.join(tmp, "out"))
    root, control = os.path.join(tmp, "root"), os.path.join(tmp, "control")
    run(["dpkg-deb", "-x", deb, root])
    run(["dpkg-deb", "-e", deb, control])
    listing = run(["dpkg-deb", "-c", deb])
    assert "./usr/lib/systemd/system/standd.service" in listing, listing
    conffiles = check_control(deb, control)
    check_files(root, conffiles)
    check_lintian(deb)


def case_install_prefix(tmp):
    prefix = os.path.join(tmp, "opt", "calstand")
    run([ARGS.cmake, "--install", ARGS.build, "--prefix", prefix])
    unit = open(os.path.join(prefix, "lib/systemd/system/standd.service"), encoding="utf-8").read()
    binary, _ = exec_start(unit)
    assert binary == os.path.join(prefix, "sbin/standd"), binary
    assert os.access(binary, os.X_OK), binary
    assert "file:%s/share/doc/calstand/operations.md" % prefix in unit, unit
    for name in ("standd.toml.example", "sim.toml"):
        assert os.path.isfile(os.path.join(prefix, "etc/standd", name)), name
    assert os.path.isfile(os.path.join(prefix, "share/standd/plans/demo.toml"))


def main():
    global ARGS
    p = argparse.ArgumentParser()
    for opt in ("--build", "--source", "--cmake", "--cpack"):
        p.add_argument(opt, required=True)
    p.add_argument("case", choices=["deb", "install_prefix"])
    ARGS = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="calstand-package-") as tmp:
        globals()["case_" + ARGS.case](tmp)
    print("ok", ARGS.case)


if __name__ == "__main__":
    main()
