"""anguilla view's capture: a page of `anguilla view` in headless Chromium
(Debian's chromium, chromium-driver, python3-selenium), into one PNG or, piped
frame by frame into ffmpeg, an MP4.  `anguilla view` writes this file next to
the page and runs it; tests/view/ imports it.

  capture.py PAGE.html --png FILE.png [--size WxH] [--fragment F]
  capture.py PAGE.html --mp4 FILE.mp4 [--fps N] [--size WxH] [--fragment F]
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import time

CHROMIUM = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")
DRIVER = ("/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver")


def find(paths, name):
    """The first of paths that exists, else name on PATH, else None."""
    for p in paths:
        if os.path.exists(p):
            return p
    return shutil.which(name)


def browser(width, height):
    """Headless Chromium of width x height CSS pixels, WebGL on SwiftShader,
    the console and network logs kept."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opt = webdriver.ChromeOptions()
    opt.binary_location = find(CHROMIUM, "chromium")
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
              "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
              "--ignore-gpu-blocklist", "--hide-scrollbars", "--force-device-scale-factor=1",
              "--window-size=%d,%d" % (width, height)):
        opt.add_argument(a)
    opt.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    drv = webdriver.Chrome(service=Service(find(DRIVER, "chromedriver")), options=opt)
    drv.set_window_size(width, height)
    inner = drv.execute_script("return [window.innerWidth, window.innerHeight]")
    if inner != [width, height]:  # the window's frame around the page: make up for it
        drv.set_window_size(2 * width - inner[0], 2 * height - inner[1])
    return drv


def load(drv, page, fragment="", timeout=60):
    """Open page (a path) at its URL fragment; wait until it says it is ready."""
    url = "file://" + os.path.abspath(page) + (("#" + fragment) if fragment else "")
    drv.get(url)
    t0 = time.time()
    while time.time() - t0 < timeout:
        if drv.execute_script("return document.documentElement.getAttribute('data-ready')"):
            drv.execute_script("return new Promise(r => requestAnimationFrame(() => r()))")
            return
        time.sleep(0.05)
    raise RuntimeError("%s: the page did not become ready in %d s" % (page, timeout))


def size_of(text):
    """(width, height) of 'WxH'."""
    w, h = text.lower().split("x")
    return int(w), int(h)


def video(drv, out, fps, width, height):
    """Every frame time k / fps of the page's run into out (H.264, yuv420p);
    the number of frames written."""
    times = drv.execute_script("return Array.from(anguilla.times)")
    if not times:
        raise RuntimeError("the page has no frames")
    t0, t1 = times[0], times[-1]
    n = int(math.floor((t1 - t0) * fps + 1e-6)) + 1
    ff = subprocess.Popen(
        ["ffmpeg", "-y", "-loglevel", "error", "-f", "image2pipe", "-framerate", str(fps),
         "-c:v", "png", "-i", "-", "-vf", "scale=%d:%d,format=yuv420p" % (width, height),
         "-c:v", "libx264", "-preset", "veryfast", "-r", str(fps), out],
        stdin=subprocess.PIPE)
    try:
        for k in range(n):
            drv.execute_script("anguilla.setTime(arguments[0])", t0 + k / fps)
            ff.stdin.write(drv.get_screenshot_as_png())
    finally:
        ff.stdin.close()
        rc = ff.wait()
    if rc:
        raise RuntimeError("ffmpeg failed (exit %d)" % rc)
    return n


def main(argv):
    """The command line above; exit 0, or 1 with a one-line message."""
    ap = argparse.ArgumentParser()
    ap.add_argument("page")
    ap.add_argument("--png")
    ap.add_argument("--mp4")
    ap.add_argument("--fps", type=float, default=30)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--fragment", default="")
    a = ap.parse_args(argv)
    w, h = size_of(a.size)
    drv = browser(w, h)
    try:
        load(drv, a.page, a.fragment)
        errors = [e["message"] for e in drv.get_log("browser") if e["level"] == "SEVERE"]
        if errors:
            raise RuntimeError("the page failed: " + errors[0])
        if a.png:
            drv.save_screenshot(a.png)
        if a.mp4:
            n = video(drv, a.mp4, a.fps, w, h)
            print("%s: %d frames, %dx%d, %g fps" % (a.mp4, n, w, h, a.fps))
    finally:
        drv.quit()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Exception as e:  # one line for anguilla view to pass on
        print("capture: %s" % str(e).strip().splitlines()[0] if str(e).strip() else e,
              file=sys.stderr)
        sys.exit(1)
