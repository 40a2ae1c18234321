"""Loads a local HTML file in headless Chromium and reports what a reader would see.

Drives Chromium over the DevTools protocol on --remote-debugging-pipe (JSON messages ended by NUL
on file descriptors 3 and 4), with the standard library only: no port, no race with other
browsers. check_page() returns the console errors and uncaught exceptions (Runtime and Log
domains, so failed resource loads count too), every <video>'s duration and ready state once its
metadata loaded (or failed), every <img>'s natural size, and a full-page PNG screenshot.
"""
import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--mute-audio", "--remote-debugging-pipe"]

# Waits until every video has its metadata (or an error), then describes videos and images.
PAGE_STATE_JS = """(async () => {
  const vids = [...document.querySelectorAll('video')];
  await Promise.all(vids.map(v => v.readyState >= 1 || v.error ? null : new Promise(done => {
    v.addEventListener('loadedmetadata', done, {once: true});
    v.addEventListener('error', done, {once: true});
    setTimeout(done, 20000);
  })));
  const num = x => Number.isFinite(x) ? x : String(x);
  return {
    videos: vids.map(v => ({duration: num(v.duration), readyState: v.readyState,
                            error: v.error ? v.error.code : null, width: v.videoWidth,
                            height: v.videoHeight})),
    images: [...document.images].map(i => ({complete: i.complete, width: i.naturalWidth,
                                            height: i.naturalHeight})),
    title: document.title,
    // Wider than the window: the reader has to scroll the whole page sideways.
    pageOverflow: document.documentElement.scrollWidth - document.documentElement.clientWidth,
    textLength: document.body ? document.body.innerText.length : 0,
  };
})()"""


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    def __init__(self, binary, timeout=60.0):
        self.profile = tempfile.mkdtemp(prefix="acerac-chromium-")
        cmd_r, self._cmd_w = os.pipe()  # we write commands, Chromium reads fd 3
        self._resp_r, resp_w = os.pipe()  # Chromium writes fd 4, we read

        def child_fds():
            # Move both ends above 4 first so the two dup2 calls cannot clobber each other.
            a = fcntl.fcntl(cmd_r, fcntl.F_DUPFD, 10)
            b = fcntl.fcntl(resp_w, fcntl.F_DUPFD, 10)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen([binary] + FLAGS + [f"--user-data-dir={self.profile}",
                                                         "about:blank"],
                                     stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log,
                                     preexec_fn=child_fds, close_fds=False)
        os.close(cmd_r)
        os.close(resp_w)
        self.timeout = timeout
        self._buf = b""
        self._next_id = 0
        self.events = []

    def _read_message(self, deadline):
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from Chromium")
            ready, _, _ = select.select([self._resp_r], [], [], left)
            if ready:
                chunk = os.read(self._resp_r, 1 << 20)
                if not chunk:
                    raise RuntimeError("Chromium closed the DevTools pipe: " + self.stderr())
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=None):
        """Sends one command and returns its result; events seen meanwhile go to self.events."""
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._cmd_w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_event(self, method, session, timeout):
        deadline = time.monotonic() + timeout
        while True:
            for e in self.events:
                if e.get("method") == method and e.get("sessionId") == session:
                    return e
            self.events.append(self._read_message(deadline))

    def drain(self, seconds):
        """Collects the events that arrive within `seconds`."""
        deadline = time.monotonic() + seconds
        try:
            while True:
                self.events.append(self._read_message(deadline))
        except TimeoutError:
            pass

    def stderr(self):
        self.log.seek(0)
        return self.log.read().decode(errors="replace")[-2000:]

    def close(self):
        try:
            self.send("Browser.close")
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._cmd_w)
        os.close(self._resp_r)
        shutil.rmtree(self.profile, ignore_errors=True)


def console_errors(events, session):
    """Console errors, uncaught exceptions and error log entries (e.g. failed loads)."""
    errors = []
    for e in events:
        if e.get("sessionId") != session:
            continue
        p = e.get("params", {})
        if e.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            errors.append("console." + p["type"] + ": " + " ".join(
                str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
        elif e.get("method") == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            errors.append("exception: " + d.get("exception", {}).get("description", d.get("text")))
        elif e.get("method") == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            entry = p["entry"]
            errors.append(f"log ({entry.get('source')}): {entry.get('text')} {entry.get('url', '')}")
    return errors


def check_page(path, binary, width=1280, height=1000):
    """Opens file `path`; returns {errors, videos, images, title, textLength, screenshot}."""
    browser = Browser(binary)
    try:
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.send("Target.attachToTarget",
                               {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Page"):
            browser.send(domain + ".enable", session=session)
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
                     session=session)
        browser.send("Page.navigate", {"url": "file://" + os.path.abspath(path)}, session=session)
        browser.wait_event("Page.loadEventFired", session, timeout=60)
        state = browser.send("Runtime.evaluate", {"expression": PAGE_STATE_JS,
                                                  "awaitPromise": True, "returnByValue": True},
                             session=session)
        if "exceptionDetails" in state:
            raise RuntimeError(f"page state script failed: {state['exceptionDetails']}")
        result = state["result"]["value"]
        shot = browser.send("Page.captureScreenshot",
                            {"format": "png", "captureBeyondViewport": True}, session=session)
        browser.drain(0.5)  # late errors (e.g. a video failing after its metadata)
        result["screenshot"] = base64.b64decode(shot["data"])
        result["errors"] = console_errors(browser.events, session)
        return result
    finally:
        browser.close()
