#!/usr/bin/env python3
"""The replay page in a real browser: headless Chromium, driven over the DevTools protocol.

    browser_check.py --superball BIN --run RUN_DIR --out DIR [--perf]

Makes the page with `superball replay`, opens it in headless Chromium (software GL: there is no
GPU), seeks through the page's hook (window.replay) and checks the screenshots by measurement:
the canvas is not blank; the robot's pixels move between t = 0 s and t = 10 s in the direction
the trajectory CSV says (camera straight down, +x right, +y up); cable colours of the tension
scale appear; the console shows the page's ready line and no error. --perf instead measures how
long the page takes to load and the frames per second it plays at. Exit 77 (a skip for ctest)
only when no Chromium is installed. Standard library only.
"""
import argparse
import csv
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

SKIP = 77
VIEWPORT = tuple(int(v) for v in os.environ.get("REPLAY_VIEWPORT", "1100x700").split("x"))


def fail(message):
    print(f"FAIL: {message}", flush=True)
    sys.exit(1)


# ---- PNG ------------------------------------------------------------------------------------
def decode_png(blob):
    """(width, height, channels, rows of bytes) of an 8-bit RGB or RGBA PNG."""
    if blob[:8] != b"\x89PNG\r\n\x1a\n":
        fail("screenshot is not a PNG")
    pos, idat, header = 8, [], None
    while pos < len(blob):
        length, kind = struct.unpack(">I4s", blob[pos:pos + 8])
        body = blob[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + length
    width, height, depth, color, _, _, interlace = header
    if depth != 8 or color not in (2, 6) or interlace:
        fail(f"unexpected PNG format depth={depth} color={color} interlace={interlace}")
    channels = 3 if color == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if kind == 1:
            for i in range(channels, stride):
                line[i] = (line[i] + line[i - channels]) & 255
        elif kind == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif kind == 3:
            for i in range(stride):
                left = line[i - channels] if i >= channels else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif kind == 4:
            for i in range(stride):
                a = line[i - channels] if i >= channels else 0
                b = prev[i]
                c = prev[i - channels] if i >= channels else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, channels, rows


def hue_deg(r, g, b):
    mx, mn = max(r, g, b), min(r, g, b)
    if mx == mn:
        return 0.0
    d = mx - mn
    if mx == r:
        h = ((g - b) / d) % 6
    elif mx == g:
        h = (b - r) / d + 2
    else:
        h = (r - g) / d + 4
    return h * 60


def measure(png):
    """Pixel classes of one canvas screenshot."""
    width, height, ch, rows = decode_png(png)
    colours = set()
    robot_n, robot_x, robot_y, cable_n, cable_hues, lit = 0, 0.0, 0.0, 0, set(), 0
    for y, line in enumerate(rows):
        for x in range(0, width):
            r, g, b = line[x * ch], line[x * ch + 1], line[x * ch + 2]
            colours.add((r >> 3, g >> 3, b >> 3))
            mx, mn = max(r, g, b), min(r, g, b)
            if mx - mn < 40 and mx > 150:
                # Rods and lit endcaps: bright and grey. The floor, grid, sky are dark.
                robot_n += 1
                robot_x += x
                robot_y += y
            elif mx - mn > 120:
                h = hue_deg(r, g, b)
                # The tension scale runs from hue 220 (0 N) to 30 (300 N); magenta targets and the
                # pink path (hue 280-345) are not on it.
                if 25 <= h <= 225:
                    cable_n += 1
                    cable_hues.add(int(h // 20))
            if mx > 20:
                lit += 1
    return {
        "width": width, "height": height, "colours": len(colours),
        "robot_pixels": robot_n,
        "robot_centroid": (robot_x / robot_n, robot_y / robot_n) if robot_n else None,
        "cable_pixels": cable_n, "cable_hue_bins": len(cable_hues),
    }


# ---- DevTools protocol over --remote-debugging-pipe ------------------------------------------
class DevTools:
    def __init__(self, chromium, profile, log_path):
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()
        self.log = open(log_path, "wb")
        args = [chromium, "--headless=new", "--no-sandbox", "--remote-debugging-pipe",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                f"--user-data-dir={profile}", f"--window-size={VIEWPORT[0]},{VIEWPORT[1]}",
                "--hide-scrollbars", "--mute-audio", "--no-first-run", "--no-default-browser-check",
                "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
                "about:blank"]

        def wire():
            # Chromium reads commands on fd 3 and writes on fd 4; via high numbers first, as the
            # pipes themselves may sit on 3 or 4.
            os.dup2(to_browser_r, 100)
            os.dup2(from_browser_w, 101)
            os.dup2(100, 3)
            os.dup2(101, 4)

        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=self.log,
                                     stderr=self.log, preexec_fn=wire, close_fds=True,
                                     pass_fds=(3, 4))
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []
        self.session = None

    def close(self):
        try:
            self.send("Browser.close", session=False, wait=False)
        except OSError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()

    def _read_message(self, deadline):
        while b"\0" not in self.buffer:
            if time.monotonic() > deadline:
                fail("Chromium did not answer over the DevTools pipe in time")
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                fail("Chromium closed the DevTools pipe (see chromium.log)")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method, params=None, session=True, wait=True, timeout=30):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self.to_browser, json.dumps(msg).encode() + b"\0")
        if not wait:
            return None
        deadline = time.monotonic() + timeout
        while True:
            m = self._read_message(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    fail(f"{method}: {m['error']}")
                return m.get("result", {})
            if "method" in m:
                self.events.append(m)

    def evaluate(self, expression, timeout=30):
        r = self.send("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                           "returnByValue": True}, timeout=timeout)
        if "exceptionDetails" in r:
            fail(f"page threw on {expression!r}: {r['exceptionDetails'].get('exception', {}).get('description', r['exceptionDetails'])}")
        return r["result"].get("value")

    def console_lines(self):
        """(level, text) of every console call, exception and log entry seen so far."""
        out = []
        for e in self.events:
            p = e.get("params", {})
            if e["method"] == "Runtime.consoleAPICalled":
                text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
                out.append((p.get("type"), text))
            elif e["method"] == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                out.append(("error", d.get("exception", {}).get("description", d.get("text", ""))))
            elif e["method"] == "Log.entryAdded":
                entry = p.get("entry", {})
                out.append((entry.get("level"), entry.get("text", "")))
        return out


def open_page(chromium, url, workdir):
    tools = DevTools(chromium, os.path.join(workdir, "profile"), os.path.join(workdir, "chromium.log"))
    try:
        return tools, load_page(tools, url)
    except BaseException:
        tools.close()  # fail() exits: never leave a browser behind
        raise


def load_page(tools, url):
    """Attaches to the browser's page, opens url, waits for window.replay: seconds it took."""
    targets = tools.send("Target.getTargets", session=False)["targetInfos"]
    page = next((t for t in targets if t["type"] == "page"), None)
    if page is None:
        page_id = tools.send("Target.createTarget", {"url": "about:blank"}, session=False)["targetId"]
    else:
        page_id = page["targetId"]
    tools.session = tools.send("Target.attachToTarget", {"targetId": page_id, "flatten": True},
                               session=False)["sessionId"]
    for domain in ("Runtime.enable", "Log.enable", "Page.enable"):
        tools.send(domain)
    tools.send("Emulation.setDeviceMetricsOverride", {"width": VIEWPORT[0], "height": VIEWPORT[1],
                                                      "deviceScaleFactor": 1, "mobile": False})
    start = time.monotonic()
    tools.send("Page.navigate", {"url": url})
    deadline = start + 30
    while not tools.evaluate("typeof window.replay === 'object'"):
        if time.monotonic() > deadline:
            errors = [t for lvl, t in tools.console_lines() if lvl in ("error", "assert")]
            fail(f"the page did not become ready in 30 s; console errors: {errors}")
        time.sleep(0.05)
    return time.monotonic() - start


def screenshot(tools, clip=None):
    params = {"format": "png", "captureBeyondViewport": False}
    if clip:
        params["clip"] = dict(clip, scale=1)
    import base64
    return base64.b64decode(tools.send("Page.captureScreenshot", params)["data"])


def com_at(csv_path, t_rel):
    """The CSV's centre of mass t_rel after the run's start (the page's clock)."""
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    t0 = float(rows[0]["time_s"])
    meta_path = csv_path[:-len(".csv")] + ".meta.json"
    if os.path.exists(meta_path):
        with open(meta_path) as f:
            t0 = min(t0, json.load(f).get("release_time_s", t0))
    best = min(rows, key=lambda r: abs(float(r["time_s"]) - t0 - t_rel))
    return float(best["com_x_m"]), float(best["com_y_m"])


def find_chromium():
    for name in (os.environ.get("SUPERBALL_CHROMIUM"), "chromium", "chromium-browser", "google-chrome"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--superball", required=True)
    ap.add_argument("--run", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--perf", action="store_true")
    a = ap.parse_args()

    chromium = find_chromium()
    if chromium is None:
        print("SKIP: no Chromium installed (Debian: apt-get install chromium; tools/lib/deps.sh "
              "installs it)", flush=True)
        return SKIP
    os.makedirs(a.out, exist_ok=True)
    html = os.path.join(a.out, "replay.html")
    t = time.monotonic()
    subprocess.run([a.superball, "replay", a.run, "--out", html], check=True)
    print(f"page: {html}, {os.path.getsize(html) / 1e6:.2f} MB, made in {time.monotonic() - t:.2f} s")

    work = tempfile.mkdtemp(prefix="replay-browser-")
    try:
        tools, ready_s = open_page(chromium, "file://" + os.path.abspath(html), work)
        try:
            if a.perf:
                return perf(tools, ready_s)
            return check(tools, a, ready_s)
        finally:
            tools.close()
            shutil.copy(os.path.join(work, "chromium.log"), os.path.join(a.out, "chromium.log"))
    finally:
        shutil.rmtree(work, ignore_errors=True)


def perf(tools, ready_s):
    load_ms = tools.evaluate("window.replay.since_navigation_ms")
    setup_ms = tools.evaluate("window.replay.load_ms")
    tools.evaluate("window.replay.setCamera('follow')")
    first = tools.evaluate("window.replay.measureFps(1000, {full: true})", timeout=60)
    played = tools.evaluate("window.replay.measureFps(8000)", timeout=60)
    rows = tools.evaluate("window.replay.rows")
    print(f"perf: {rows} rows; ready {load_ms:.0f} ms after navigation start (script set-up "
          f"{setup_ms:.0f} ms; {ready_s:.2f} s seen from the test); playing at 1x: first second "
          f"{first['fps']:.1f} frames/s at full resolution, then {played['fps']:.1f} frames/s "
          f"drawn at {played['render_scale'] * 100:.0f} % resolution, "
          f"{played['script_ms_per_frame']:.1f} ms of page script per frame; viewport "
          f"{VIEWPORT[0]}x{VIEWPORT[1]}")
    errors = [t for lvl, t in tools.console_lines() if lvl in ("error", "assert")]
    if errors:
        fail(f"console errors: {errors}")
    return 0


def check(tools, a, ready_s):
    print(f"page ready {ready_s:.2f} s after navigation")
    duration = tools.evaluate("window.replay.duration")
    if duration < 10:
        fail(f"the committed run lasts {duration:.1f} s; the check needs 10 s")
    tools.evaluate("window.replay.setCamera('top')")
    rect = tools.evaluate("window.replay.canvasRect()")
    shots = {}
    for t in (0.0, 10.0):
        state = tools.evaluate(f"window.replay.seek({t})")
        png = screenshot(tools, rect)
        with open(os.path.join(a.out, f"top-t{int(t)}.png"), "wb") as f:
            f.write(png)
        shots[t] = measure(png)
        print(f"t={t:4.1f} s: page com ({state['com'][0]:.2f}, {state['com'][1]:.2f}); {shots[t]}")
    clock = tools.evaluate("document.getElementById('clock').textContent")
    # The README's picture: the follow camera at 10 s, the whole page.
    tools.evaluate("window.replay.setCamera('follow'); window.replay.seek(10)")
    with open(os.path.join(a.out, "replay-follow-t10.png"), "wb") as f:
        f.write(screenshot(tools))

    problems = []
    for t, m in shots.items():
        if m["colours"] < 40 or m["robot_pixels"] < 150:
            problems.append(f"t={t}: canvas looks blank ({m['colours']} colours, "
                            f"{m['robot_pixels']} robot pixels)")
        if m["cable_pixels"] < 100 or m["cable_hue_bins"] < 1:
            problems.append(f"t={t}: no cable colours ({m['cable_pixels']} pixels)")
    if not clock.startswith("10.00"):
        problems.append(f"the overlay's clock says {clock!r} after seeking to 10 s")
    c0, c1 = shots[0.0]["robot_centroid"], shots[10.0]["robot_centroid"]
    x0, y0 = com_at(os.path.join(a.run, "trajectory.csv"), 0.0)
    x1, y1 = com_at(os.path.join(a.run, "trajectory.csv"), 10.0)
    want = (x1 - x0, -(y1 - y0))  # screen y grows downward
    if c0 and c1:
        got = (c1[0] - c0[0], c1[1] - c0[1])
        moved_px = math.hypot(*got)
        cosine = (got[0] * want[0] + got[1] * want[1]) / (moved_px * math.hypot(*want) or 1)
        print(f"robot moved {moved_px:.0f} px on screen ({got[0]:+.0f}, {got[1]:+.0f}); the "
              f"trajectory says ({x1 - x0:+.2f}, {y1 - y0:+.2f}) m; cosine {cosine:.3f}")
        if math.hypot(*want) < 0.5:
            problems.append("the committed run moves less than 0.5 m in 10 s: no direction to check")
        elif moved_px < 20 or cosine < 0.9:
            problems.append(f"robot pixels moved {moved_px:.0f} px at cosine {cosine:.3f} to the "
                            "trajectory's direction (want >= 20 px, >= 0.9)")

    lines = tools.console_lines()
    errors = [t for lvl, t in lines if lvl in ("error", "assert")]
    if not any(lvl == "log" and t.startswith("replay ready") for lvl, t in lines):
        problems.append(f"the page's ready line never reached the console: {lines}")
    if errors:
        problems.append(f"console errors: {errors}")
    print(f"console: {len(lines)} lines, {len(errors)} errors")
    for p in problems:
        print(f"FAIL: {p}")
    if problems:
        return 1
    print("replay browser check passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
