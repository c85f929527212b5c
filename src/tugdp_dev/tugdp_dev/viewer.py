"""A real viewer for the tests: Foxglove Studio's last prebuilt web build (@foxglove/studio-base
1.48.0, MPL-2.0) in Debian's Chromium, headless with software WebGL, driven over the DevTools
protocol (CDP) through a pipe, so nothing listens but the page's own HTTP server on 127.0.0.1.

    install()                       npm ci of viewer/package-lock.json into .viewer/, and
                                    chromium with apt-get when it is missing (once; a marker)
    Server(layouts, files)          the page, the bundle, layouts.json and the bag files, with
                                    Range requests (206), on an ephemeral port
    Browser()                       chromium and its CDP session (a context manager)
    view(browser, url, until)       open a URL, look (DOM and screenshot) until `until` reports
                                    nothing unmet, read the Problems tab: a View
    series_pixels, grid_affine,     pixel analysis on a View: a plot's series colours, map ->
    pixels, centroid_and_axis       screen from a 3D panel's grid, masked pixels, their axis

URL parameters the app reads: ds=remote-file&ds.url=<bag URL> or
ds=foxglove-websocket&ds.url=ws://127.0.0.1:PORT; layoutId=<a key of layouts>; time=<RFC 3339>.
"""
from __future__ import annotations

import base64
import contextlib
import hashlib
import io
import json
import math
import mimetypes
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import IO, Any
from urllib.parse import urlencode

import numpy as np
from PIL import Image

from tugdp_dev import checkout
from tugdp_dev.procs import alive

ROOT = checkout.ROOT  # the repository
DATA = Path(__file__).resolve().parent / 'viewer'  # package.json, package-lock.json, index.html
PREFIX = ROOT / '.viewer'  # npm's install (gitignored)
MODULES = PREFIX / 'node_modules'
STUDIO = MODULES / '@foxglove' / 'studio-base' / 'assets'
MARKER = PREFIX / 'installed'
CHROMIUM = Path('/usr/bin/chromium')
WINDOW = (1600, 1000)  # screenshot size (px)


class ViewerError(RuntimeError):
    """The viewer could not be installed, started or read: the message names what failed."""


# --- install ---------------------------------------------------------------------------

def _lock_digest() -> str:
    h = hashlib.sha256()
    for name in ('package.json', 'package-lock.json'):
        h.update((DATA / name).read_bytes())
    return h.hexdigest()


def install() -> None:
    """Install the viewer on demand (never in the normal setup): npm ci of the pinned
    package-lock.json into .viewer/, and chromium with apt-get (as root) when /usr/bin/chromium
    is missing. A marker holding the lock's digest makes a second call cost a stat or two; a
    changed lock installs again."""
    digest = _lock_digest()
    if not (MARKER.is_file() and MARKER.read_text().strip() == digest and (STUDIO / 'index.js').is_file()):
        _npm_ci()
        MARKER.write_text(digest + '\n')
    if not CHROMIUM.exists():
        _apt_install_chromium()


def _npm_ci() -> None:
    npm = shutil.which('npm')
    if npm is None:
        raise ViewerError('viewer install: npm not found (it comes with Debian\'s nodejs and npm packages)')
    PREFIX.mkdir(exist_ok=True)
    for name in ('package.json', 'package-lock.json'):
        shutil.copyfile(DATA / name, PREFIX / name)
    p = subprocess.run([npm, 'ci', '--no-audit', '--no-fund', '--ignore-scripts'], cwd=PREFIX,
                       capture_output=True, text=True, timeout=900)
    if p.returncode != 0 or not (STUDIO / 'index.js').is_file():
        raise ViewerError(f'viewer install: npm ci in {PREFIX} failed (exit {p.returncode}): '
                          f'{(p.stderr or p.stdout).strip()[-2000:]}')


def _apt_install_chromium() -> None:
    if os.geteuid() != 0:
        raise ViewerError(f'viewer install: {CHROMIUM} is missing and only root can apt-get install chromium')
    env = dict(os.environ, DEBIAN_FRONTEND='noninteractive')
    for cmd in (['apt-get', 'update'], ['apt-get', 'install', '-y', 'chromium']):
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=1800)
        if p.returncode != 0:
            raise ViewerError(f'viewer install: {" ".join(cmd)} failed (exit {p.returncode}): '
                              f'{(p.stderr or p.stdout).strip()[-2000:]}')
    if not CHROMIUM.exists():
        raise ViewerError(f'viewer install: apt-get install chromium left no {CHROMIUM}')


# --- the HTTP server -------------------------------------------------------------------

class Handler(BaseHTTPRequestHandler):
    """A request to a Server (`site`, set by the subclass each Server makes): the page, the
    bundle and React, the layouts, its files; each file with Range requests."""

    site: Server

    def log_message(self, format: str, *args: Any) -> None:  # quiet
        pass

    def do_GET(self) -> None:
        path = self.path.split('?', 1)[0]
        if path in ('/', '/index.html'):
            return self.send_bytes((DATA / 'index.html').read_bytes(), 'text/html; charset=utf-8')
        if path == '/favicon.ico':  # none: say so without an error in the page's console
            self.send_response(HTTPStatus.NO_CONTENT)
            self.end_headers()
            return None
        if path == '/layouts.json':
            return self.send_bytes(json.dumps(self.site.layouts).encode(), 'application/json')
        head, _, rest = path.lstrip('/').partition('/')
        target: Path | None = None
        if head == 'files':
            target = self.site.files.get(rest)
        elif head in self.site.roots and '..' not in rest.split('/'):
            target = self.site.roots[head] / rest
        if target is None or not target.is_file():
            return self.send_error(HTTPStatus.NOT_FOUND)
        self.send_file(target, cache=head != 'files')

    def send_bytes(self, body: bytes, kind: str) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header('Content-Type', kind)
        self.send_header('Content-Length', str(len(body)))
        self.send_header('Cache-Control', 'no-store')
        self.end_headers()
        self.wfile.write(body)

    def send_file(self, target: Path, cache: bool) -> None:
        """target, or the byte range asked of it; the app's own files may be cached
        (a reload costs no 60 MB again), the bags not (one may be recorded anew)."""
        size = target.stat().st_size
        start, end = 0, size - 1
        ranged = self.headers.get('Range')
        if ranged is not None:
            m = re.fullmatch(r'bytes=(\d*)-(\d*)', ranged.strip())
            if m is None or (m[1] == '' and m[2] == ''):
                return self.send_error(HTTPStatus.REQUESTED_RANGE_NOT_SATISFIABLE)
            if m[1] == '':  # a suffix: the last N bytes
                start = max(0, size - int(m[2]))
            else:
                start = int(m[1])
                end = min(end, int(m[2])) if m[2] else end
            if start > end or start >= size:
                self.send_response(HTTPStatus.REQUESTED_RANGE_NOT_SATISFIABLE)
                self.send_header('Content-Range', f'bytes */{size}')
                self.send_header('Content-Length', '0')
                self.end_headers()
                return
        self.send_response(HTTPStatus.PARTIAL_CONTENT if ranged is not None else HTTPStatus.OK)
        kind = mimetypes.guess_type(target.name)[0] or 'application/octet-stream'
        if target.suffix == '.wasm':
            kind = 'application/wasm'
        self.send_header('Content-Type', kind)
        self.send_header('Accept-Ranges', 'bytes')
        self.send_header('Content-Length', str(end - start + 1))
        if ranged is not None:
            self.send_header('Content-Range', f'bytes {start}-{end}/{size}')
        self.send_header('ETag', f'"{size}-{target.stat().st_mtime_ns}"')
        self.send_header('Cache-Control', 'max-age=86400' if cache else 'no-store')
        self.end_headers()
        with target.open('rb') as f, contextlib.suppress(BrokenPipeError, ConnectionResetError):
            f.seek(start)
            left = end - start + 1
            while left > 0:  # the app opens a file with a GET it aborts at once
                chunk = f.read(min(left, 1 << 20))
                if not chunk:
                    break
                self.wfile.write(chunk)
                left -= len(chunk)


class Server:
    """The page and everything it loads, on 127.0.0.1 (ephemeral port), with Range requests:
    / (viewer/index.html), /studio/ (the bundle), /react/, /react-dom/, /layouts.json
    ({id: {name, data}}) and /files/<name> for each of `files`. A context manager."""

    def __init__(self, layouts: dict[str, dict[str, Any]], files: dict[str, Path] | None = None) -> None:
        self.layouts = {k: {'name': k, 'data': v} for k, v in layouts.items()}
        self.files = dict(files or {})
        self.roots = {'studio': STUDIO, 'react': MODULES / 'react', 'react-dom': MODULES / 'react-dom'}

        class Bound(Handler):  # the handler of this server's requests
            pass

        Bound.site = self
        self.httpd = ThreadingHTTPServer(('127.0.0.1', 0), Bound)
        self.httpd.daemon_threads = True
        self.port = int(self.httpd.server_address[1])
        self.url = f'http://127.0.0.1:{self.port}/'
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={'poll_interval': 0.05},
                                       name='viewer-http', daemon=True)

    def file_url(self, name: str) -> str:
        """The URL of one of `files`."""
        if name not in self.files:
            raise KeyError(f'viewer server: no file {name!r} (it serves {sorted(self.files)})')
        return f'{self.url}files/{name}'

    def __enter__(self) -> Server:
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=10)


# --- Chromium over the DevTools protocol ---------------------------------------------------

FLAGS = ('--headless', '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--disable-quic', '--no-first-run', '--no-default-browser-check', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--disable-extensions', '--hide-scrollbars',
         '--mute-audio', '--password-store=basic', '--remote-debugging-pipe')


class Browser:
    """Headless Chromium with a fresh profile and one page, driven over CDP through
    --remote-debugging-pipe (fds 3 and 4). A context manager: leaving it closes the browser,
    kills its process group if it lingers and removes the profile, also on failure."""

    def __init__(self, window: tuple[int, int] = WINDOW, start_timeout_s: float = 60.0) -> None:
        self.window = window
        self.start_timeout_s = start_timeout_s
        self.proc: subprocess.Popen[bytes] | None = None
        self.profile: str | None = None
        self.log: IO[bytes] | None = None  # chromium's stderr
        self.session = ''
        self.console: list[str] = []  # console errors and warnings, uncaught exceptions, failed loads
        self._tx: io.FileIO | None = None  # the pipe to chromium (its fd 3) and from it (its fd 4)
        self._rx: io.FileIO | None = None
        self._next = 0
        self._results: dict[int, dict[str, Any]] = {}
        self._cond = threading.Condition()
        self._closed = False

    # lifecycle
    def __enter__(self) -> Browser:
        try:
            self.start()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        if not CHROMIUM.exists():
            raise ViewerError(f'chromium did not start: {CHROMIUM} is missing (viewer.install() installs it)')
        self.profile = tempfile.mkdtemp(prefix='tugdp-chromium-')
        self.log = tempfile.TemporaryFile()  # noqa: SIM115  chromium's stderr for the error messages; close() closes it
        to_r, to_w = os.pipe()
        from_r, from_w = os.pipe()
        w, h = self.window
        # sh moves the pipes to the fds chromium reads (3) and writes (4): no preexec_fn
        cmd = ['/bin/sh', '-c', 'exec 3<&0 4>&1 0</dev/null 1>&2; exec "$@"', 'sh', str(CHROMIUM), *FLAGS,
               f'--window-size={w},{h}', f'--user-data-dir={self.profile}', 'about:blank']
        self._tx = os.fdopen(to_w, 'wb', buffering=0)
        self._rx = os.fdopen(from_r, 'rb', buffering=0)
        try:
            self.proc = subprocess.Popen(cmd, stdin=to_r, stdout=from_w, stderr=self.log, start_new_session=True)
        except OSError as e:
            raise ViewerError(f'chromium did not start: {e}') from None
        finally:
            os.close(to_r)
            os.close(from_w)
        threading.Thread(target=self._read, args=(self._rx,), name='viewer-cdp', daemon=True).start()
        try:
            targets = self.call('Target.getTargets', session='', timeout=self.start_timeout_s)
        except ViewerError as e:
            raise ViewerError(f'chromium did not start: {e}') from None
        pages = [t['targetId'] for t in targets['targetInfos'] if t['type'] == 'page']
        target = pages[0] if pages else self.call('Target.createTarget', {'url': 'about:blank'}, session='')['targetId']
        self.session = self.call('Target.attachToTarget', {'targetId': target, 'flatten': True},
                                 session='')['sessionId']
        for method in ('Page.enable', 'Runtime.enable', 'Log.enable'):
            self.call(method)
        self.call('Emulation.setDeviceMetricsOverride', {'width': w, 'height': h, 'deviceScaleFactor': 1,
                                                         'mobile': False})

    def close(self) -> None:
        proc, self.proc = self.proc, None
        if proc is not None:
            if proc.poll() is None:
                with contextlib.suppress(ViewerError, OSError):
                    self.call('Browser.close', session='', timeout=5)
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(timeout=10)
            for sig in (15, 9):  # whatever of its process group is left (zygote, renderers, GPU)
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(proc.pid, sig)
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(timeout=10)
                    if not alive(proc.pid, group=True):
                        break
        for f in (self._tx, self._rx):
            if f is not None:
                with contextlib.suppress(OSError):
                    f.close()
        self._tx = self._rx = None
        if self.log is not None:
            self.log.close()
            self.log = None
        if self.profile is not None:
            shutil.rmtree(self.profile, ignore_errors=True)
            self.profile = None

    def log_tail(self, n: int = 1500) -> str:
        if self.log is None:
            return ''
        self.log.seek(0)
        text = self.log.read().decode(errors='replace')
        return text[-n:].strip()

    # the protocol
    def _read(self, rx: io.FileIO) -> None:
        """Chromium's messages (JSON, each ended by a NUL): answers to `call`, events to _event."""
        buf = b''
        while True:
            try:
                chunk = rx.read(1 << 16)
            except (OSError, ValueError):
                chunk = b''
            if not chunk:
                break
            buf += chunk
            *messages, buf = buf.split(b'\0')
            for raw in messages:
                msg = json.loads(raw)
                if 'id' in msg:
                    with self._cond:
                        self._results[msg['id']] = msg
                        self._cond.notify_all()
                else:
                    self._event(msg)
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    def _event(self, msg: dict[str, Any]) -> None:
        method, p = msg.get('method'), msg.get('params', {})
        if method == 'Runtime.consoleAPICalled' and p.get('type') in ('error', 'warning', 'assert'):
            text = ' '.join(str(a.get('value', a.get('description', ''))) for a in p.get('args', []))
            self.console.append(f'console.{p["type"]}: {text}')
        elif method == 'Runtime.exceptionThrown':
            d = p.get('exceptionDetails', {})
            self.console.append(f'exception: {d.get("exception", {}).get("description", d.get("text", ""))}')
        elif method == 'Log.entryAdded' and p.get('entry', {}).get('level') == 'error':
            e = p['entry']
            self.console.append(f'log.error: {e.get("text", "")} {e.get("url", "")}'.strip())

    def call(self, method: str, params: dict[str, Any] | None = None, session: str | None = None,
             timeout: float = 60.0) -> dict[str, Any]:
        """One CDP command (on the page's session unless session='' for the browser)."""
        with self._cond:
            self._next += 1
            i = self._next
        msg: dict[str, Any] = {'id': i, 'method': method, 'params': params or {}}
        sid = self.session if session is None else session
        if sid:
            msg['sessionId'] = sid
        try:
            if self._tx is None:
                raise OSError('not started')
            self._tx.write(json.dumps(msg).encode() + b'\0')
        except OSError as e:
            raise ViewerError(f'CDP {method}: chromium is gone ({e}); its log: {self.log_tail()}') from None
        deadline = time.monotonic() + timeout
        with self._cond:
            while i not in self._results:
                left = deadline - time.monotonic()
                if self._closed or left <= 0:
                    why = 'chromium closed the pipe' if self._closed else f'no answer within {timeout:.0f} s'
                    raise ViewerError(f'CDP {method}: {why}; its log: {self.log_tail()}')
                self._cond.wait(min(left, 1.0))
            reply = self._results.pop(i)
        if 'error' in reply:
            raise ViewerError(f'CDP {method} failed: {reply["error"].get("message")}')
        result: dict[str, Any] = reply.get('result', {})
        return result

    def evaluate(self, expression: str, timeout: float = 60.0) -> Any:
        """The value of a JavaScript expression in the page (promises awaited)."""
        r = self.call('Runtime.evaluate', {'expression': expression, 'returnByValue': True, 'awaitPromise': True},
                      timeout=timeout)
        if 'exceptionDetails' in r:
            d = r['exceptionDetails']
            raise ViewerError(f'page script failed: {d.get("exception", {}).get("description", d.get("text"))}')
        return r.get('result', {}).get('value')

    def navigate(self, url: str) -> None:
        r = self.call('Page.navigate', {'url': url})
        if r.get('errorText'):
            raise ViewerError(f'chromium could not open {url}: {r["errorText"]}')

    def screenshot(self) -> bytes:
        """The page as a PNG of the window's size."""
        return base64.b64decode(self.call('Page.captureScreenshot', {'format': 'png'})['data'])


# --- what the page shows ---------------------------------------------------------------------

@dataclass(frozen=True)
class Rect:
    """A screen rectangle (px, the page's CSS pixels = screenshot pixels)."""

    x: int
    y: int
    w: int
    h: int

    @staticmethod
    def of(r: list[float]) -> Rect:
        return Rect(round(r[0]), round(r[1]), round(r[2]), round(r[3]))

    def crop(self, image: np.ndarray) -> np.ndarray:
        return image[max(self.y, 0):self.y + self.h, max(self.x, 0):self.x + self.w]


@dataclass(frozen=True)
class Panel:
    id: str  # the layout's panel id, e.g. '3D!scene'
    title: str
    rect: Rect
    canvas: Rect | None  # its largest canvas: the 3D scene, a plot's chart
    legend: tuple[str, ...]  # a plot's legend labels


@dataclass
class View:
    """One look at the page: the screenshot and what the DOM says."""

    url: str
    png: bytes = field(repr=False)
    image: np.ndarray = field(repr=False)  # H x W x 3, uint8 (RGB)
    panels: dict[str, Panel] = field(repr=False)
    time: str  # the playback time display (seconds)
    topics: dict[str, str]  # the sidebar's topics and their message counts
    problem_count: int = 0  # the Problems tab's badge
    problems: list[str] | None = None  # the Problems tab's entries; None: not read
    console: list[str] = field(default_factory=list, repr=False)
    unmet: list[str] = field(default_factory=list)  # what `until` still reported at the end
    elapsed_s: float = 0.0

    def save(self, path: Path) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(self.png)
        return path

    def panel(self, panel_id: str) -> Panel:
        if panel_id not in self.panels:
            raise ViewerError(f'no panel {panel_id} on the page (it has {sorted(self.panels)})')
        return self.panels[panel_id]


# The DOM facts a View holds (Foxglove Studio 1.48: panels carry
# data-testid="panel-mouseenter-container <id>", the topic list data-topic attributes).
PAGE_JS = r"""
(() => {
  const rect = (e) => { const r = e.getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; };
  const panels = [];
  for (const p of document.querySelectorAll('[data-testid^="panel-mouseenter-container"]')) {
    const canvases = [...p.querySelectorAll('canvas')].map(rect).filter((r) => r[2] > 0 && r[3] > 0)
      .sort((a, b) => b[2] * b[3] - a[2] * a[3]);
    panels.push({
      id: p.dataset.testid.replace('panel-mouseenter-container', '').trim(),
      title: p.querySelector('[data-testid=mosaic-drag-handle]')?.textContent ?? '',
      rect: rect(p), canvas: canvases[0] ?? null,
      legend: [...p.querySelectorAll('[class*="-plotName"]')].map((e) => e.textContent),
    });
  }
  const topics = {};
  for (const e of document.querySelectorAll('[data-topic][data-topic-stat=count]')) {
    topics[e.dataset.topic] = e.textContent;
  }
  const time = document.querySelector('[data-testid=PlaybackTime-text] input')?.value ?? '';
  const tab = [...document.querySelectorAll('[role=tab]')].find((t) => t.textContent.startsWith('Problems'));
  const problemCount = Number(tab?.textContent.replace('Problems', '') || 0);  // its badge
  return { panels, topics, time, problemCount };
})()
"""

# Open the sidebar's Problems tab; then its entries, or [] once it says it has none.
PROBLEMS_CLICK_JS = """((tab) => { tab?.click(); return tab !== undefined; })(
  [...document.querySelectorAll('[role=tab]')].find((t) => t.textContent.startsWith('Problems')))"""
PROBLEMS_JS = r"""
(() => {
  const content = document.querySelector('[class*="-tabContent"]');
  if (!content) return null;
  if (content.textContent.includes('No problems found')) return [];
  const items = [...content.querySelectorAll('li')].map((e) => e.textContent);
  return items.length ? items : null;
})()
"""


def look(browser: Browser, url: str) -> View | None:
    """A View of the page now, or None while the app has no panels yet."""
    page = browser.evaluate(PAGE_JS)
    if not page['panels']:
        return None
    png = browser.screenshot()
    image = np.asarray(Image.open(io.BytesIO(png)).convert('RGB'))
    panels = {p['id']: Panel(p['id'], p['title'], Rect.of(p['rect']),
                             Rect.of(p['canvas']) if p['canvas'] else None, tuple(p['legend']))
              for p in page['panels']}
    return View(url, png, image, panels, page['time'], dict(page['topics']), int(page['problemCount']),
                console=list(browser.console))


def view(browser: Browser, url: str, until: Callable[[View], list[str]] | None = None,
         timeout_s: float = 240.0, poll_s: float = 2.0, problems_s: float = 15.0) -> View:
    """Open url and look until `until(view)` reports nothing unmet, or timeout_s passed, or the
    Problems tab has counted a problem for problems_s (a connection refused, a file that does
    not open): the View then carries what was still unmet. Then read the Problems tab. The
    screenshot is the last look's, taken before the tab was opened."""
    start = time.monotonic()
    browser.console.clear()
    browser.navigate(url)
    deadline = start + timeout_s
    last: View | None = None
    troubled: float | None = None  # since when the page has counted a problem
    while True:
        try:
            v = look(browser, url)
        except ViewerError:  # the page between two documents; chromium gone: say so
            if browser.proc is None or browser.proc.poll() is not None:
                raise
            v = None
        if v is not None:
            v.unmet = until(v) if until is not None else []
            last = v
            if not v.unmet:
                break
            troubled = (troubled or time.monotonic()) if v.problem_count else None
            if troubled is not None and time.monotonic() - troubled > problems_s:
                break
        if time.monotonic() > deadline:
            if last is None:
                raise ViewerError(f'the viewer showed no panel within {timeout_s:.0f} s of opening {url}; '
                                  f'page console: {browser.console[-10:]}')
            break
        time.sleep(poll_s)
    assert last is not None
    if browser.evaluate(PROBLEMS_CLICK_JS):
        end = time.monotonic() + 20.0
        while last.problems is None and time.monotonic() < end:
            last.problems = browser.evaluate(PROBLEMS_JS)
            if last.problems is None:
                time.sleep(0.2)
    last.console = list(browser.console)
    last.elapsed_s = time.monotonic() - start
    return last


def bag_url(server: Server, name: str, layout_id: str, t_s: float | None = None, t0_ns: int = 0) -> str:
    """The viewer's URL opening one of the server's bag files with a layout, at t_s seconds
    after t0_ns (ns since the epoch: the bag's first log time)."""
    params = {'ds': 'remote-file', 'ds.url': server.file_url(name), 'layoutId': layout_id}
    if t_s is not None:
        params['time'] = rfc3339(t0_ns + round(t_s * 1e9))
    return f'{server.url}?{urlencode(params)}'


def live_url(server: Server, port: int, layout_id: str) -> str:
    """The viewer's URL on a live Foxglove WebSocket server at ws://127.0.0.1:port."""
    params = {'ds': 'foxglove-websocket', 'ds.url': f'ws://127.0.0.1:{port}', 'layoutId': layout_id}
    return f'{server.url}?{urlencode(params)}'


def rfc3339(t_ns: int) -> str:
    """ns since the epoch as RFC 3339 with nanoseconds (what the app's time= takes)."""
    from datetime import UTC, datetime
    sec, ns = divmod(t_ns, 1_000_000_000)
    return datetime.fromtimestamp(sec, UTC).strftime('%Y-%m-%dT%H:%M:%S') + f'.{ns:09d}Z'


# --- pixels ----------------------------------------------------------------------------------

def hex_rgb(colour: str) -> tuple[int, int, int]:
    """'#rrggbb' (or '#rrggbbaa') as (r, g, b)."""
    c = colour.lstrip('#')
    return int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16)


def darker(rgb: tuple[int, int, int], amount: float = 0.3) -> tuple[int, int, int]:
    """rgb with its HSL lightness lowered by `amount` (tinycolor's darken(30): the colour of
    a Plot's points in Foxglove 1.48)."""
    import colorsys
    h, lightness, s = colorsys.rgb_to_hls(*(c / 255.0 for c in rgb))
    r, g, b = colorsys.hls_to_rgb(h, max(0.0, lightness - amount), s)
    return round(r * 255), round(g * 255), round(b * 255)


def near(image: np.ndarray, rgb: tuple[int, int, int], tol: int) -> np.ndarray:
    """Where image is within tol of rgb on every channel."""
    return np.asarray(np.abs(image.astype(int) - np.array(rgb)).max(axis=-1) <= tol)


def series_pixels(v: View, panel_id: str, colours: list[str], tol: int = 40) -> dict[str, tuple[int, float]]:
    """For each series colour of a plot: how many pixels of its chart have it (its line or
    its darker points), and how far right the rightmost is (0..1 of the chart's width)."""
    p = v.panel(panel_id)
    if p.canvas is None:
        return dict.fromkeys(colours, (0, 0.0))
    chart = p.canvas.crop(v.image)
    out = {}
    for c in colours:
        rgb = hex_rgb(c)
        chroma = chart.max(axis=-1).astype(int) - chart.min(axis=-1) >= 25  # not the greys of axes and text
        mask = (near(chart, rgb, tol) | near(chart, darker(rgb), tol)) & chroma
        cols = np.flatnonzero(mask.any(axis=0))
        out[c] = (int(mask.sum()), float(cols[-1] + 1) / chart.shape[1] if cols.size else 0.0)
    return out


@dataclass(frozen=True)
class Affine:
    """map (m, ENU) to screen (px) for a top-down camera with east right, north up:
    px = x0 + sx x, py = y0 + sy y (sy < 0)."""

    x0: float
    sx: float
    y0: float
    sy: float

    def to_px(self, x: float, y: float) -> tuple[float, float]:
        return self.x0 + self.sx * x, self.y0 + self.sy * y

    def to_map(self, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (px - self.x0) / self.sx, (py - self.y0) / self.sy


def grid_mask(image: np.ndarray) -> np.ndarray:
    """The 1 m grid's pixels: its green at half alpha over the light background (the
    berth's and the arrows' saturated green, the hull's blue are not)."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return np.asarray((g - r >= 15) & (g - r <= 70) & (b - r >= 5) & (b - r <= 45) & (g >= 150))


def _lines(profile: np.ndarray) -> list[float]:
    """Centres of the runs of a projection where it is at least half its peak."""
    if profile.max() <= 0:
        return []
    on = profile >= 0.5 * profile.max()
    out, i = [], 0
    while i < on.size:
        if on[i]:
            j = i
            while j + 1 < on.size and on[j + 1]:
                j += 1
            w = profile[i:j + 1].astype(float)
            out.append(float((np.arange(i, j + 1) * w).sum() / w.sum()))
            i = j + 1
        else:
            i += 1
    return out


def grid_affine(v: View, panel_id: str, lo: float, hi: float) -> Affine:
    """Calibrate map -> screen from a 3D panel's square grid of 1 m cells spanning lo..hi m on
    both axes: its vertical lines are x = lo, lo + 1, ..., hi from left to right, its
    horizontal ones y = hi ... lo from top to bottom. ViewerError unless every line is found
    where a straight fit puts it (within 2 px)."""
    p = v.panel(panel_id)
    if p.canvas is None:
        raise ViewerError(f'{panel_id}: no canvas')
    mask = grid_mask(p.canvas.crop(v.image))
    n = round(hi - lo) + 1
    fits = []
    for axis, offset in ((0, p.canvas.x), (1, p.canvas.y)):
        found = _lines(mask.sum(axis=axis))
        if len(found) != n:
            raise ViewerError(f'{panel_id}: found {len(found)} grid lines along {"xy"[axis]}, expected {n} '
                              f'(the grid spans {lo:g}..{hi:g} m in 1 m cells)')
        m = np.arange(n) + lo if axis == 0 else hi - np.arange(n)
        scale, origin = np.polyfit(m, np.array(found) + offset, 1)
        worst = float(np.abs(origin + scale * m - np.array(found) - offset).max())
        if worst > 2.0:
            raise ViewerError(f'{panel_id}: grid lines along {"xy"[axis]} off a straight fit by {worst:.1f} px')
        fits.append((float(origin), float(scale)))
    (x0, sx), (y0, sy) = fits
    return Affine(x0, sx, y0, sy)


def pixels(v: View, panel_id: str, mask_of: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Screen coordinates (N x 2: px, py) of a panel canvas's pixels where mask_of is true."""
    p = v.panel(panel_id)
    if p.canvas is None:
        return np.zeros((0, 2))
    ys, xs = np.nonzero(mask_of(p.canvas.crop(v.image)))
    return np.column_stack([xs + p.canvas.x, ys + p.canvas.y]).astype(float)


def centroid_and_axis(points: np.ndarray) -> tuple[np.ndarray, float]:
    """The centroid of N x 2 points and the direction of their principal axis (rad, in
    (-pi/2, pi/2], from the first coordinate towards the second)."""
    c = points.mean(axis=0)
    w, vec = np.linalg.eigh(np.cov((points - c).T))
    d = vec[:, int(np.argmax(w))]
    a = math.atan2(d[1], d[0])
    if a <= -math.pi / 2:
        a += math.pi
    elif a > math.pi / 2:
        a -= math.pi
    return c, a


def versions() -> dict[str, str]:
    """What install() put in place: Foxglove Studio's pinned web build and the Chromium found."""
    lock = json.loads((DATA / 'package-lock.json').read_text())
    studio = lock.get('packages', {}).get('node_modules/@foxglove/studio-base', {}).get('version', '?')
    p = subprocess.run([str(CHROMIUM), '--version'], capture_output=True, text=True, timeout=30) \
        if CHROMIUM.exists() else None
    return {'@foxglove/studio-base': studio,
            'chromium': p.stdout.strip() if p is not None and p.returncode == 0 else 'missing'}


def main(argv: list[str] | None = None) -> int:
    """`scripts/tugdp setup --viewer`: install the real viewer of `scripts/tugdp test -m viewer`
    now (the viewer tests install it themselves on their first run otherwise)."""
    import argparse
    ap = argparse.ArgumentParser(prog='scripts/tugdp setup --viewer', description=main.__doc__)
    ap.parse_args(argv)
    try:
        install()
    except ViewerError as exc:
        print(f'tugdp setup: {exc}', file=sys.stderr)
        return 2
    print('tugdp setup: the viewer is installed: ' + ', '.join(f'{k} {v}' for k, v in versions().items())
          + f' ({PREFIX}, {CHROMIUM})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
