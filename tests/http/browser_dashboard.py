#!/usr/bin/python3
"""The dashboard in a real browser: headless Chromium (Debian's chromium + chromium-driver,
driven by python3-selenium) against the real standd on TCP with a token and the real sim_stand.

    browser_dashboard.py --standd BUILD/daemon/standd --sim BUILD/sim_stand/sim_stand \
        --source SRC --artifacts BUILD/test-artifacts [--docs-screenshot docs/dashboard.png]

Checks what issue 13's acceptance names: GET / carries a Content-Security-Policy and the page
references only same-origin files; at /#token=… the stand view names the stand's axes (from the
config); choosing the plan with a prompt and pressing Start shows `waiting` and the prompt's
text; Confirm leads to `done`; the live plot is drawn; every result row's data-value equals
/v1/sessions/{id}/result to 1e-9; the browser logs no SEVERE message; the screenshot
(ARTIFACTS/dashboard.png) is not one colour; at 390x844 the key controls are on screen without
horizontal scrolling; a fresh tab without the token gets the sign-in form and the token there
opens the stand. Exit status 0 = pass; a failed check raises and says why.
"""

import argparse
import html.parser
import json
import os
import re
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import zlib

# Registered whether or not the browser is there (scripts/test installs it beside the build,
# after configuring): without it, a skip that says so (ctest lists it), never a silent pass.
if not all(os.path.exists(p) for p in ("/usr/bin/chromium", "/usr/bin/chromedriver")):
    print("dashboard_browser: skipped: no /usr/bin/chromium or /usr/bin/chromedriver "
          "(scripts/deps test installs chromium and chromium-driver)")
    sys.exit(77)

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.common.exceptions import StaleElementReferenceException
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

PLAN = "dashboard-prompt"
TOKEN = "dash-Token_0123456789"

ARGS = None
TMP = None


# ---------------------------------------------------------------- the stand

def free_port():
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    return port


def write(path, text, mode=None):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    if mode is not None:
        os.chmod(path, mode)
    return path


def sim_config_text():
    with open(os.path.join(ARGS.source, "config", "sim.toml"), encoding="utf-8") as f:
        text = f.read()
    plans = os.path.join(TMP, "plans")
    os.makedirs(plans)
    shutil.copy(os.path.join(ARGS.source, "tests", "http", PLAN + ".toml"), plans)
    token_file = write(os.path.join(TMP, "token"), TOKEN + "\n", 0o600)
    for old, new in (
            ('api = "unix:/run/standd/api.sock"', 'api = "tcp:127.0.0.1:%d"' % free_port()),
            ('token_file = "/etc/standd/token"', 'token_file = "%s"' % token_file),
            ('state_dir = "/tmp/calstand-sim/state"', 'state_dir = "%s/state"' % TMP),
            ('plans_dirs = ["/etc/standd/plans", "/usr/share/standd/plans"]',
             'plans_dirs = ["%s"]' % plans)):
        assert old in text, old
        text = text.replace(old, new)
    return text


class Stand:
    """sim_stand and standd (on TCP with TOKEN, serving SRC/www through --www)."""

    def __init__(self):
        text = sim_config_text()
        self.axes = re.findall(r'^\[\[table\.axis\]\]\nname = "([^"]+)"', text, re.M)
        assert len(self.axes) >= 2, self.axes
        self.port = int(re.search(r'^api = "tcp:127\.0\.0\.1:(\d+)"', text, re.M).group(1))
        self.procs = []
        sim_config = write(os.path.join(TMP, "sim.toml"), text)
        sim = subprocess.Popen([ARGS.sim, "--config", sim_config, "--port", "0", "--no-links"],
                               stdout=subprocess.PIPE, stderr=open(os.path.join(TMP, "sim.log"), "wb"))
        self.procs.append(sim)
        ready, _, _ = select.select([sim.stdout], [], [], 15)
        assert ready, "sim_stand: no ready line within 15 s"
        line = json.loads(sim.stdout.readline().decode())
        modbus_port = int(line["modbus"].rsplit(":", 1)[1])
        imu = line["imu"].split(":", 1)[1]
        text = re.sub(r"^port = 1502$", "port = %d" % modbus_port, text, count=1, flags=re.M)
        text = re.sub(r'^device = "/tmp/calstand-sim/imu-slcan".*$', 'device = "%s"' % imu, text,
                      count=1, flags=re.M)
        config = write(os.path.join(TMP, "standd.toml"), text)
        self.log_path = os.path.join(TMP, "standd.log")
        standd = subprocess.Popen(
            [ARGS.standd, "--config", config, "--www", os.path.join(ARGS.source, "www")],
            stdout=open(self.log_path, "wb"), stderr=subprocess.STDOUT)
        self.procs.append(standd)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            assert standd.poll() is None, "standd exited: " + self.log()
            try:
                status, body, _ = self.get("/v1/health", token=False)
                if status == 200 and json.loads(body).get("imu_streaming"):
                    return
            except OSError:
                pass
            time.sleep(0.2)
        raise AssertionError("standd not ready within 20 s: " + self.log())

    def log(self):
        with open(self.log_path, "rb") as f:
            return f.read().decode(errors="replace")[-3000:]

    def url(self, path):
        return "http://127.0.0.1:%d%s" % (self.port, path)

    def get(self, path, token=True):
        req = urllib.request.Request(self.url(path))
        if token:
            req.add_header("Authorization", "Bearer " + TOKEN)
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, r.read(), r.headers
        except urllib.error.HTTPError as e:
            return e.code, e.read(), e.headers

    def stop(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()


# ---------------------------------------------------------------- static checks

class References(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.urls = []
        self.inline = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("src", "href", "action", "data", "poster"):
            if a.get(key) is not None:
                self.urls.append((tag, a[key]))
        if tag in ("script", "style") and a.get("src") is None:
            self.inline.append(tag)
        if "style" in a or any(k.startswith("on") for k in a):
            self.inline.append("%s attribute" % tag)


def same_origin(url):
    return not re.match(r"^([a-zA-Z][a-zA-Z0-9+.-]*:|//)", url)


def check_static(stand):
    status, body, headers = stand.get("/", token=False)
    assert status == 200, "GET / without a token: %d" % status
    csp = headers.get("Content-Security-Policy", "")
    for part in ("default-src 'self'", "script-src 'self'", "connect-src 'self'", "frame-ancestors 'none'"):
        assert part in csp, "CSP lacks %s: %r" % (part, csp)
    assert "unsafe-inline" not in csp and "unsafe-eval" not in csp, csp
    assert headers.get("X-Content-Type-Options") == "nosniff", headers
    assert headers.get("Referrer-Policy") == "no-referrer", headers
    assert headers.get("ETag"), headers
    page = References()
    page.feed(body.decode())
    assert not page.inline, "inline script or style in index.html: %s" % page.inline
    assert page.urls, "index.html references nothing"
    modules = []
    for tag, url in page.urls:
        if url.startswith("#"):
            continue
        assert same_origin(url), "index.html references another origin: <%s> %s" % (tag, url)
        s, data, h = stand.get("/" + url.lstrip("/"), token=False)
        assert s == 200, "%s: %d" % (url, s)
        assert h.get("Content-Security-Policy") == csp
        if url.endswith(".js") and url != "js/chart.js":
            modules.append(data.decode())
    # Every module the page imports is same-origin and relative too.
    seen = set()
    while modules:
        text = modules.pop()
        for spec in re.findall(r"""(?:import|from)\s*\(?\s*['"]([^'"]+)['"]""", text):
            assert spec.startswith("./"), "a module imports %s" % spec
            if spec in seen:
                continue
            seen.add(spec)
            s, data, _ = stand.get("/" + spec[2:], token=False)
            assert s == 200, "%s: %d" % (spec, s)
            modules.append(data.decode())
    for text in [stand.get("/style.css", token=False)[1].decode()]:
        for url in re.findall(r"url\(\s*['\"]?([^'\")]+)", text):
            assert same_origin(url) or url.startswith("data:"), "style.css loads %s" % url
    assert stand.get("/v1/stand", token=False)[0] == 401, "the API must still need the token"
    print("static: CSP, nosniff, same-origin references (%d modules) ok" % (len(seen) + 1))


# ---------------------------------------------------------------- PNG

def png_pixels(data):
    """(width, height, channels, rows as bytes) of an 8-bit non-interlaced RGB/RGBA PNG."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", chunk)
            assert depth == 8 and colour in (2, 6) and interlace == 0, (depth, colour, interlace)
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(channels, stride):
                line[i] = (line[i] + line[i - channels]) & 255
        elif f == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif f == 3:
            for i in range(stride):
                left = line[i - channels] if i >= channels else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - channels] if i >= channels else 0
                b = prev[i]
                c = prev[i - channels] if i >= channels else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, channels, rows


def check_not_blank(path):
    with open(path, "rb") as f:
        width, height, channels, rows = png_pixels(f.read())
    counts = {}
    for y in range(0, height, 4):
        row = rows[y]
        for x in range(0, width * channels, 4 * channels):
            px = row[x:x + 3]
            counts[px] = counts.get(px, 0) + 1
    total = sum(counts.values())
    top = max(counts.values())
    assert len(counts) >= 16, "%s: only %d colours" % (path, len(counts))
    assert top < 0.97 * total, "%s: %.1f%% one colour" % (path, 100.0 * top / total)
    print("screenshot %s: %dx%d, %d colours, the commonest %.0f%%" %
          (path, width, height, len(counts), 100.0 * top / total))


# ---------------------------------------------------------------- the browser

def browser():
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1280,1000", "--no-first-run", "--disable-extensions",
                "--user-data-dir=" + os.path.join(TMP, "chromium")):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def by_testid(driver, testid):
    return driver.find_element(By.CSS_SELECTOR, '[data-testid="%s"]' % testid)


def wait_for(driver, what, predicate, timeout):
    try:
        # The views re-render as data arrives: an element found a moment ago may be replaced.
        return WebDriverWait(driver, timeout, poll_frequency=0.2,
                             ignored_exceptions=(StaleElementReferenceException,)).until(
                                 lambda d: predicate(d))
    except Exception as e:
        state = driver.execute_script(
            "const s = document.querySelector('[data-testid=state]');"
            "const e = document.getElementById('session-error');"
            "return (s ? s.textContent : '?') + ' / ' + (e ? e.textContent : '');")
        raise AssertionError("%s within %d s (state/error: %s): %s" % (what, timeout, state, e))


def severe_messages(driver, allowed):
    out = []
    for entry in driver.get_log("browser"):
        if entry.get("level") != "SEVERE":
            continue
        if any(re.search(a, entry.get("message", "")) for a in allowed):
            continue
        out.append(entry["message"])
    return out


def choose_plan(driver):
    plan = by_testid(driver, "plan")
    if plan.tag_name == "select":
        wait_for(driver, "the plan list", lambda d: PLAN in [
            o.get_attribute("value") for o in Select(by_testid(d, "plan")).options], 10)
        Select(by_testid(driver, "plan")).select_by_value(PLAN)
        return "select"
    plan.clear()
    plan.send_keys(PLAN)
    return "text field"


def canvas_drawn(driver, testid):
    return driver.execute_script("""
        const c = document.querySelector('[data-testid="%s"]');
        if (!c || c.width === 0 || c.height === 0) return 0;
        const chart = window.Chart && Chart.getChart(c);
        const points = chart ? chart.data.datasets.reduce((n, d) => n + d.data.length, 0) : 0;
        const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let painted = 0;
        for (let i = 3; i < px.length; i += 4) if (px[i] !== 0) ++painted;
        return points > 0 ? painted : 0;""" % testid)


def run_session(driver, stand):
    driver.get(stand.url("/#token=" + TOKEN))
    # /v1/stand's axes are a JSON object (its keys come sorted by name), so the set is compared.
    wait_for(driver, "the stand view names the axes %s" % stand.axes, lambda d: sorted(
        d.execute_script("return [...document.querySelectorAll('#axes tbody tr')]"
                         ".map((r) => r.dataset.axis + ':' + r.querySelector('th').textContent)"))
        == sorted("%s:%s" % (a, a) for a in stand.axes), 15)
    assert driver.execute_script("return location.hash") == "", "the token stays in the URL"
    assert not by_testid(driver, "signin").is_displayed(), "sign-in shown despite the token"
    kind = choose_plan(driver)
    driver.find_element(By.ID, "dut").send_keys("DUT-browser-1")
    by_testid(driver, "start").click()
    wait_for(driver, "state waiting", lambda d: by_testid(d, "state").text == "waiting", 90)
    prompt = by_testid(driver, "prompt")
    assert prompt.is_displayed() and prompt.text == "Check the IMU cable, then press Confirm", prompt.text
    assert by_testid(driver, "confirm").is_enabled()
    by_testid(driver, "confirm").click()
    wait_for(driver, "state done", lambda d: by_testid(d, "state").text == "done", 150)
    session_id = by_testid(driver, "session-id").text
    assert session_id, "no session id shown"
    wait_for(driver, "the live plot drawn", lambda d: canvas_drawn(d, "live-plot") > 500, 10)
    assert by_testid(driver, "live-plot").is_displayed()
    # The plan's [stop_early] targets are drawn as lines at their values.
    targets = driver.execute_script("""
        const chart = Chart.getChart(document.querySelector('[data-testid="live-plot"]'));
        const out = {};
        for (const d of chart.data.datasets)
          if (d.label.startsWith('target ')) out[d.label.slice(7)] = d.data.map((p) => p.y);
        return out;""")
    want = {"bias": 1e-7, "scale_error": 1e-8, "nonorthogonality": 1e-8}
    assert set(targets) == set(want), targets
    for group, ys in targets.items():
        assert ys and all(y == want[group] for y in ys), (group, ys)
    print("session %s: waiting, prompt, confirm, done (plan from a %s); live plot drawn" %
          (session_id, kind))
    return session_id, kind


def check_result(driver, stand, session_id):
    status, body, _ = stand.get("/v1/sessions/%s/result" % session_id)
    assert status == 200, status
    result = json.loads(body)
    expected = {}
    for triad in ("accelerometer", "gyroscope"):
        t = result[triad]
        if t.get("identifiable") is False:
            continue
        for group, keys in (("bias", "xyz"), ("scale_error", "xyz")):
            for i, k in enumerate(keys):
                expected["%s.%s.%s" % (triad, group, k)] = t[group][i]
        for k in ("xy", "xz", "yz"):
            expected["%s.nonorthogonality.%s" % (triad, k)] = t["nonorthogonality"][k]
    assert len(expected) >= 9, expected
    wait_for(driver, "the result table", lambda d: len(d.find_elements(
        By.CSS_SELECTOR, '[data-testid="result"] tr[data-param]')) == len(expected), 15)
    shown = driver.execute_script("""
        const out = {};
        for (const r of document.querySelectorAll('[data-testid="result"] tr[data-param]'))
          out[r.dataset.param] = r.dataset.value;
        return out;""")
    assert set(shown) == set(expected), (sorted(shown), sorted(expected))
    for name, want in expected.items():
        got = shown[name]
        if want is None:
            assert got == "", "%s: %r for a parameter not estimated" % (name, got)
            continue
        assert abs(float(got) - want) <= 1e-9, "%s: page %s, API %r" % (name, got, want)
    print("result: %d rows equal /v1/sessions/%s/result to 1e-9" % (len(expected), session_id))
    # Nothing rendered as a JavaScript value's text instead of its content.
    text = driver.execute_script("return document.body.innerText")
    for junk in ("[object ", "undefined", "NaN", "\nnull\n"):
        assert junk not in text, "the page shows %r" % junk
    # The stand view's commanded angles are the last step's, as positions.csv has them.
    status, body, _ = stand.get("/v1/sessions/%s/positions.csv" % session_id)
    assert status == 200, status
    lines = [l for l in body.decode().splitlines() if l.strip() and not l.startswith("#")]
    last = dict(zip(lines[0].split(","), lines[-1].split(",")))
    rows = driver.execute_script(
        "return document.querySelectorAll('[data-testid=\"positions\"] tbody tr').length")
    assert rows == len(lines) - 1, "the evidence table has %d rows, positions.csv %d" % (
        rows, len(lines) - 1)
    for axis in stand.axes:
        want = float(last["cmd_%s_deg" % axis])
        # Read in one script: the stand table is rebuilt every second.
        got = driver.execute_script(
            "return document.querySelector('[data-testid=\"commanded-%s\"]').textContent" % axis)
        assert abs(float(got) - want) <= 1e-6 * max(1.0, abs(want)), (axis, got, want)
    print("stand: commanded angles of the last step shown")
    # The Allan deviation of step 0's samples, fetched and computed in the page.
    by_testid(driver, "adev-go").click()
    wait_for(driver, "the Allan deviation plot", lambda d: canvas_drawn(d, "adev-plot") > 500, 20)
    note = driver.execute_script("return document.getElementById('adev-msg').textContent")
    assert re.fullmatch(r"\d+ samples", note), note
    print("adev: step 0 plotted (%s)" % note)


def check_phone(driver):
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": 390, "height": 844, "deviceScaleFactor": 1, "mobile": True})
    time.sleep(0.5)
    layout = driver.execute_script("""
        const out = {scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth,
                     controls: {}};
        for (const id of ['plan', 'start', 'state', 'abort', 'reset', 'live-plot', 'result']) {
          const e = document.querySelector('[data-testid="' + id + '"]');
          const r = e.getBoundingClientRect();
          out.controls[id] = [r.left, r.right, r.width, r.height];
        }
        return out;""")
    width = layout["innerWidth"]
    assert width == 390, layout
    assert layout["scrollWidth"] <= width, "horizontal scroll at 390 px: %s" % layout
    for name, (left, right, w, h) in layout["controls"].items():
        if name == "result":  # a wide table scrolls inside its own box
            assert left >= 0 and w > 0, (name, left, right)
            continue
        assert w > 0 and h > 0 and left >= 0 and right <= width, "%s off screen at 390 px: %s" % (
            name, (left, right, w, h))
    driver.save_screenshot(os.path.join(ARGS.artifacts, "dashboard-phone.png"))
    driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    print("phone: 390x844 without horizontal scroll, key controls on screen")


def screenshot(driver):
    path = os.path.join(ARGS.artifacts, "dashboard.png")
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": 1280, "height": min(max(900, height), 3000),
                            "deviceScaleFactor": 1, "mobile": False})
    time.sleep(0.5)
    driver.execute_script("window.scrollTo(0, 0)")
    driver.save_screenshot(path)
    driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    check_not_blank(path)
    if ARGS.docs_screenshot:
        shutil.copy(path, ARGS.docs_screenshot)
    return path


def check_signin(driver, stand):
    """A new tab has no token: the sign-in form, and the token typed there opens the stand."""
    driver.switch_to.new_window("tab")
    driver.get(stand.url("/"))
    wait_for(driver, "the sign-in form", lambda d: by_testid(d, "signin").is_displayed(), 10)
    by_testid(driver, "token").send_keys(TOKEN + "\n")
    wait_for(driver, "the stand after sign-in", lambda d: len(d.find_elements(
        By.CSS_SELECTOR, "#axes tbody tr")) == len(stand.axes), 10)
    assert driver.execute_script("return document.cookie") == "", "the page set a cookie"
    print("sign-in: form shown without a token, the token opens the stand, no cookie")


def main():
    global ARGS, TMP
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--sim", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--artifacts", required=True)
    p.add_argument("--docs-screenshot")
    ARGS = p.parse_args()
    os.makedirs(ARGS.artifacts, exist_ok=True)
    TMP = tempfile.mkdtemp(prefix="calstand-dash-")
    stand = None
    driver = None
    try:
        stand = Stand()
        check_static(stand)
        driver = browser()
        session_id, kind = run_session(driver, stand)
        check_result(driver, stand, session_id)
        screenshot(driver)
        check_phone(driver)
        # A daemon without GET /v1/plans answers 404 there and the page falls back to a text
        # field; that one refusal is the only error message allowed, and only then.
        allowed = [r"/v1/plans - Failed to load resource: .* 404"] if kind == "text field" else []
        severe = severe_messages(driver, allowed)
        assert not severe, "SEVERE browser messages:\n" + "\n".join(severe)
        print("console: no SEVERE message")
        check_signin(driver, stand)
    except BaseException:
        if stand:
            sys.stderr.write("standd log:\n" + stand.log() + "\n")
        if driver:
            try:
                driver.save_screenshot(os.path.join(ARGS.artifacts, "dashboard-failure.png"))
                for entry in driver.get_log("browser"):
                    sys.stderr.write("browser: %s\n" % entry)
            except Exception:
                pass
        raise
    finally:
        if driver:
            driver.quit()
        if stand:
            stand.stop()
        shutil.rmtree(TMP, ignore_errors=True)
    print("dashboard browser test: pass")


if __name__ == "__main__":
    main()
