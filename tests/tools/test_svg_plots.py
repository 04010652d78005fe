"""The SVG figures of standcal (allan, sensitivity) and of the EKF convergence study, parsed as
XML: one ADEV path and one band per channel, every series of a panel its own (colour, dash,
marker) combination, and each legend inside its plot's width with no two entries overlapping.

Usage: test_svg_plots.py STANDCAL PLOT_EKF_CONVERGENCE SOURCE_DIR CASE
CASE: allan | sensitivity | convergence
"""
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

NS = {"s": "http://www.w3.org/2000/svg"}
STANDCAL, PLOT_CONV, SRC, CASE = sys.argv[1:5]


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def text_width(text, font):  # the writer's own estimate (svg_plot.hpp): 0.6 em a character
    return len(text) * 0.6 * font


def check_panels(root):
    """Distinct series styles per panel and a legend that fits; returns the panels."""
    width = float(root.get("width"))
    panels = root.findall("s:g[@class='panel']", NS)
    check(panels, "no panel")
    for p in panels:
        plot = p.find(".//s:rect[@class='plot-area']", NS)
        check(plot is not None, "panel without a plot area")
        px, pw = float(plot.get("x")), float(plot.get("width"))
        check(px >= 0 and px + pw <= width + 1e-6, "plot area outside the figure")
        styles = {}
        for s in p.findall(".//s:path[@class='series']", NS):
            markers = p.find(".//s:g[@class='markers'][@data-label='%s']" % s.get("data-label"), NS)
            marker = None if markers is None or len(markers) == 0 else markers[0].tag
            key = (s.get("stroke"), s.get("stroke-dasharray"), s.get("stroke-opacity"), marker)
            check(key not in styles,
                  "series %r and %r look the same: %r" % (styles.get(key), s.get("data-label"), key))
            styles[key] = s.get("data-label")
        legend = p.find("s:g[@class='legend']", NS)
        check(legend is not None, "panel without a legend")
        box = legend.find("s:rect[@class='legend-box']", NS)
        bx, bw = float(box.get("x")), float(box.get("width"))
        check(bx >= px - 1e-6 and bx + bw <= px + pw + 1e-6,
              "legend [%g, %g] beyond the plot [%g, %g]" % (bx, bx + bw, px, px + pw))
        rows = {}
        for t in legend.findall("s:text", NS):
            x, font = float(t.get("x")), float(t.get("font-size"))
            right = x + text_width(t.text, font)
            check(right <= bx + bw + 1e-6, "legend text %r runs past the box" % t.text)
            rows.setdefault(t.get("y"), []).append((x, right, t.text))
        for entries in rows.values():
            entries.sort()
            for (_, r0, t0), (x1, _, t1) in zip(entries, entries[1:]):
                check(r0 <= x1 - 30, "legend entries %r and %r overlap" % (t0, t1))
    return panels


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    check(r.returncode == 0, "%s exited %d: %s" % (args, r.returncode, r.stderr))
    return r


def case_allan(tmp):
    # 100 s at 100 Hz: white noise and a random walk too slow to resolve (the bound is drawn).
    rng = np.random.default_rng(1212)
    n, fs = 10000, 100.0
    a = np.empty((n, 7))
    a[:, 0] = np.arange(n) / fs
    for c in range(6):
        a[:, 1 + c] = rng.normal(0, 1e-3 * np.sqrt(fs), n) + np.concatenate(
            [[0.0], np.cumsum(rng.normal(0, 5e-5 / np.sqrt(fs), n - 1))])
    npy, svg = os.path.join(tmp, "a.npy"), os.path.join(tmp, "allan.svg")
    np.save(npy, a)
    run([STANDCAL, "allan", npy, "--svg", svg])
    root = ET.parse(svg).getroot()
    panels = check_panels(root)
    check(len(panels) == 2, "allan: expected an accelerometer and a gyroscope panel")
    names = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]
    adev = [s.get("data-label") for s in root.iter("{%s}path" % NS["s"])
            if s.get("class") == "series" and s.get("data-label").endswith(" ADEV")]
    bands = [s.get("data-label") for s in root.iter("{%s}path" % NS["s"])
             if s.get("class") == "band"]
    check(sorted(adev) == sorted(n + " ADEV" for n in names), "ADEV paths: %r" % adev)
    check(sorted(bands) == sorted(n + " confidence band" for n in names), "bands: %r" % bands)
    labels = [s.get("data-label") for s in root.iter("{%s}path" % NS["s"])]
    for n in names:
        for term in ("fitted model", "white noise N/√τ",
                     "random walk bound (not resolved)"):
            check(n + " " + term in labels, "allan: no %r line for %s" % (term, n))
    # Each ADEV path has one vertex per τ of the curve.
    run([STANDCAL, "allan", npy, "--json", os.path.join(tmp, "a.json")])
    import json
    doc = json.load(open(os.path.join(tmp, "a.json")))
    for s in root.iter("{%s}path" % NS["s"]):
        if s.get("data-label") == "acc_x ADEV":
            vertices = s.get("d").count("M") + s.get("d").count("L")
            check(vertices == len(doc["channels"]["acc_x"]["tau"]),
                  "acc_x ADEV: %d vertices for %d τ" % (vertices,
                                                        len(doc["channels"]["acc_x"]["tau"])))


def case_sensitivity(tmp):
    svg = os.path.join(tmp, "sens.svg")
    run([STANDCAL, "sensitivity", "--plan", os.path.join(SRC, "plans/demo.toml"), "--config",
         os.path.join(SRC, "config/standd.example.toml"), "--max-arcsec", "30", "--step-arcsec",
         "10", "--csv", os.path.join(tmp, "sens.csv"), "--svg", svg])
    root = ET.parse(svg).getroot()
    panels = check_panels(root)
    check(len(panels) == 2, "sensitivity: two panels")
    for p in panels:
        series = p.findall(".//s:path[@class='series']", NS)
        check(len(series) >= 12, "sensitivity: %d series in a panel" % len(series))
        colours = {s.get("stroke") for s in series}
        check(len(colours) == len(series) // 2, "one colour per parameter: %r" % colours)
    # bias.x and nonorthogonality.yz: the pair the old figure drew in one purple.
    acc = panels[0]
    by_label = {s.get("data-label"): s.get("stroke")
                for s in acc.findall(".//s:path[@class='series']", NS)}
    check(by_label["bias.x, commanded"] != by_label["nonorthogonality.yz, commanded"],
          "bias.x and nonorthogonality.yz share a colour")


def case_convergence(tmp):
    csv = os.path.join(tmp, "conv.csv")
    rng = np.random.default_rng(7)
    with open(csv, "w") as f:
        f.write("study,x,parameter,ekf_rms_err,ekf_sigma,plain_rms_err,plain_sigma,"
                "batch_rms_err,batch_sigma\n")
        for study, xs in (("steps", range(1, 25)), ("dwell", (1, 2, 5, 10, 20, 50, 100))):
            for x in xs:
                for p in ("bias.x", "scale_error.x", "nonorthogonality.xy"):
                    v = rng.uniform(1e-5, 1e-3, 6)
                    batch = "nan,nan" if study == "steps" and x < 10 else "%g,%g" % (v[4], v[5])
                    f.write("%s,%g,%s,%g,%g,%g,%g,%s\n" % (study, x, p, *v[:4], batch))
    svg = os.path.join(tmp, "conv.svg")
    run([PLOT_CONV, csv, svg])
    root = ET.parse(svg).getroot()
    panels = check_panels(root)
    check(len(panels) == 4, "convergence: four panels")
    for p in panels:
        check(len(p.findall(".//s:path[@class='series']", NS)) == 5, "convergence: 5 series")


with tempfile.TemporaryDirectory() as tmp:
    {"allan": case_allan, "sensitivity": case_sensitivity, "convergence": case_convergence}[CASE](tmp)
print("ok")
