"""A report page opened in headless Chromium, as a reader's browser would: does it load with no console
error or failed request, does every image decode and every link resolve, and what does it look like
(a screenshot, checked for size and for not being blank).

Chromium is driven over the DevTools protocol on a pipe (`--remote-debugging-pipe`: JSON messages
ending in NUL on file descriptors 3 and 4), in a fresh profile, with no network services; nothing
listens on a port."""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import signal
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np

from topobench_sim.errors import InputError

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--hide-scrollbars", "--remote-debugging-pipe")
# What the page reports back: every image (source, decoded, width) and every link target.
_INVENTORY = ("JSON.stringify({images: [...document.images].map(i => [i.currentSrc || i.src, i.complete, i.naturalWidth]),"
              " links: [...document.querySelectorAll('a[href]')].map(a => a.getAttribute('href'))})")


@dataclass(frozen=True)
class PageCheck:
    """What the browser found: one line per problem (empty when the page works), how many images and
    links it checked, and the screenshot it took."""

    problems: tuple[str, ...]
    images: int
    links: int
    screenshot: Path
    size: tuple[int, int]


def chromium() -> str:
    """The Chromium executable, or a one-line error saying how to install it."""
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise InputError("chromium", "not installed", "apt-get install chromium (scripts/setup-system.sh does it)")


class _Pipe:
    """A Chromium process and its DevTools pipe: `call` sends a command and waits for its answer,
    keeping every event that arrives meanwhile in `events`."""

    def __init__(self, width: int, height: int, log: Path) -> None:
        self.profile = tempfile.mkdtemp(prefix="topobench-chromium-")
        to_browser, self._out = _high_pipe()
        self._in, from_browser = _high_pipe()
        args = [chromium(), *FLAGS, f"--user-data-dir={self.profile}", f"--window-size={width},{height}", "about:blank"]
        logfd = _high(os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644))
        try:
            self.pid = os.posix_spawn(args[0], args, dict(os.environ), setsid=True, file_actions=[
                (os.POSIX_SPAWN_DUP2, to_browser, 3), (os.POSIX_SPAWN_DUP2, from_browser, 4),
                (os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0), (os.POSIX_SPAWN_DUP2, logfd, 1),
                (os.POSIX_SPAWN_DUP2, logfd, 2)])
        finally:
            for fd in (to_browser, from_browser, logfd):
                os.close(fd)
        self._buf, self._id, self.events = b"", 0, []

    def call(self, method: str, params: dict | None = None, session: str | None = None, timeout: float = 30.0) -> dict:
        """Send one command; its result (an error answer raises RuntimeError)."""
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}} | ({"sessionId": session} if session else {})
        os.write(self._out, json.dumps(msg).encode() + b"\0")
        answer = self.wait(lambda m: m.get("id") == self._id, timeout)
        if "error" in answer:
            raise RuntimeError(f"{method}: {answer['error'].get('message')}")
        return answer.get("result", {})

    def wait(self, match, timeout: float = 30.0) -> dict:
        """The first message `match` accepts (events before it are kept)."""
        end = time.monotonic() + timeout
        while True:
            while b"\0" in self._buf:
                raw, self._buf = self._buf.split(b"\0", 1)
                msg = json.loads(raw)
                if match(msg):
                    return msg
                self.events.append(msg)
            left = end - time.monotonic()
            if left <= 0 or not select.select([self._in], [], [], left)[0]:
                raise TimeoutError("Chromium did not answer in time")
            chunk = os.read(self._in, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed its DevTools pipe")
            self._buf += chunk

    def close(self) -> None:
        """Ask the browser to quit; end its process group if it has not within 10 s."""
        try:
            os.write(self._out, json.dumps({"id": 0, "method": "Browser.close"}).encode() + b"\0")
        except OSError:
            pass
        end = time.monotonic() + 10
        while time.monotonic() < end and os.waitpid(self.pid, os.WNOHANG) == (0, 0):
            time.sleep(0.05)
        try:
            os.killpg(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
        except (ProcessLookupError, ChildProcessError):
            pass
        for fd in (self._in, self._out):
            os.close(fd)
        shutil.rmtree(self.profile, ignore_errors=True)


def _high(fd: int) -> int:
    """The descriptor moved above 9, so that placing descriptors at 1–4 in the child never overwrites it."""
    import fcntl

    high = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
    os.close(fd)
    return high


def _high_pipe() -> tuple[int, int]:
    """A pipe (read end, write end), both ends above descriptor 9."""
    r, w = os.pipe()
    return _high(r), _high(w)


def _problems_in(events: list[dict]) -> list[str]:
    """Console errors, uncaught exceptions and failed requests among the page's events."""
    out = []
    for e in events:
        method, p = e.get("method"), e.get("params", {})
        if method == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            out.append(f"uncaught exception: {d.get('exception', {}).get('description') or d.get('text')}")
        elif method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append("console error: " + " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
        elif method == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            out.append(f"browser error: {p['entry'].get('text')} {p['entry'].get('url', '')}".strip())
        elif method == "Network.loadingFailed" and not p.get("canceled"):
            out.append(f"failed request: {p.get('errorText')}")
    return list(dict.fromkeys(out))


def _link_problem(href: str, page: Path, ids: set[str]) -> str | None:
    """Why a link of the page does not resolve, or None: a fragment names an element, a relative or
    file: link names an existing file; the page links to nothing outside (it must work offline)."""
    url = urlparse(href)
    if url.scheme in ("http", "https"):
        return f"link to {href}: the page must work offline"
    if url.scheme in ("", "file"):
        if not url.path:
            return None if not url.fragment or url.fragment in ids else f"link to #{url.fragment}: no such element"
        target = Path(unquote(url.path)) if url.scheme == "file" else page.parent / unquote(url.path)
        return None if target.exists() else f"link to {href}: {target} does not exist"
    return None if url.scheme == "data" else f"link to {href}: unknown scheme"


def non_blank(png: bytes) -> bool:
    """Whether a screenshot shows something: pixels vary and more than a handful of colours appear."""
    import cv2

    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    return img is not None and float(img.std()) > 5.0 and len(np.unique(img.reshape(-1, 3), axis=0)) > 16


def check_page(page: Path, screenshot: Path, width: int = 1280, height: int = 900, timeout: float = 60.0) -> PageCheck:
    """Open `page` (an HTML file) in headless Chromium and check it; write a `width`×`height` PNG
    screenshot of its top to `screenshot`."""
    import cv2

    page = Path(page).resolve()
    if not page.is_file():
        raise InputError(page, "page not found", "write the report first (topobench report)")
    log = Path(tempfile.mkstemp(prefix="topobench-chromium-", suffix=".log")[1])
    browser = _Pipe(width, height, log)
    try:
        target = browser.call("Target.createTarget", {"url": "about:blank"}, timeout=timeout)["targetId"]
        sid = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            browser.call(f"{domain}.enable", session=sid)
        browser.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": height, "deviceScaleFactor": 1,
                                                             "mobile": False}, session=sid)
        browser.call("Page.navigate", {"url": page.as_uri()}, session=sid)
        browser.wait(lambda m: m.get("method") == "Page.loadEventFired", timeout)
        found = browser.call("Runtime.evaluate", {"expression": _INVENTORY, "returnByValue": True}, session=sid)
        inventory = json.loads(found["result"]["value"])
        ids = set(json.loads(browser.call("Runtime.evaluate", {"expression": "JSON.stringify([...document.querySelectorAll("
                                                               "'[id]')].map(e => e.id))", "returnByValue": True},
                                                               session=sid)["result"]["value"]))
        png = base64.b64decode(browser.call("Page.captureScreenshot", {"format": "png"}, session=sid)["data"])
    except (TimeoutError, RuntimeError) as exc:
        raise InputError(page, f"headless Chromium failed: {exc}", f"see {log}") from None
    finally:
        browser.close()
    problems = _problems_in(browser.events)
    problems += [f"image {src if not src.startswith('data:') else src[:40] + '…'} did not decode"
                 for src, done, w in inventory["images"] if not done or not w]
    problems += [p for p in (_link_problem(h, page, ids) for h in inventory["links"]) if p]
    shot = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    size = (int(shot.shape[1]), int(shot.shape[0])) if shot is not None else (0, 0)
    if size != (width, height):
        problems.append(f"screenshot is {size[0]}×{size[1]}, not {width}×{height}")
    if not non_blank(png):
        problems.append("screenshot is blank")
    from topobench_sim.io.atomic import write_bytes_atomic

    write_bytes_atomic(Path(screenshot), png)
    log.unlink(missing_ok=True)
    return PageCheck(tuple(problems), len(inventory["images"]), len(inventory["links"]), Path(screenshot), size)
