"""`scripts/tugdp animate BAG [--out FILE]`: the berthing as a video, drawn from a bag alone.

A north-up view of map_ned (east to the right, north up, equal aspect): the hull at the true
pose, the observer's estimate as a ghost, the reference pose, berth B, the track so far and
each tug at its contact point, its arrow along its push direction as long as the force it
delivered (red within 5 % of its limit). Beside it: a read-out of sim time and the errors
(to B and to the reference), each tug's force against its limit, the watch circle (p - p_d in
mm) and both errors against time. MP4 (H.264, yuv420p, through ffmpeg) or, for a --out ending
in .gif, a GIF (through Pillow). By default the whole run lasts CLIP_S (15 s) of video.
"""
from __future__ import annotations

import argparse
import math
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrow, Polygon

from tugdp_analysis import bagseries
from tugdp_analysis.plot import hull
from tugdp_core import build as core_build
from tugdp_core import graph
from tugdp_core.maths import ssa
from tugdp_core.scene import HULL_LENGTH_M
from tugdp_sim import bag

WIDTH_PX, HEIGHT_PX, DPI = 1280, 720, 100  # frame size (px, even for yuv420p) and dots per inch
READOUT_PT = 11.0  # read-out font size (pt)
READOUT_LEFT_PX, READOUT_RIGHT_PX, READOUT_TOP_PX = 723, 985, 64  # labels' left, numbers' right, first baseline
FPS, GIF_FPS = 25, 10  # video frames per second (1/s)
CLIP_S = 15.0  # default video length (s of video)
ARROW_M_PER_N = 2.0  # arrow length per delivered force (m/N): a 0.5 N push draws 1 m
NEAR_LIMIT = 0.95  # share of f_max from which a tug is drawn red
MARGIN_M = HULL_LENGTH_M / 2 + 1.5  # view margin around every pose the run visits (m)
TRAIL_FRAMES = 40  # frames of the watch circle's trail
# The topics the drawing needs (the ship: ship/state; read_series already insists on it).
NEEDED = (graph.SHIP_STATE, graph.OBSERVER_STATE, graph.REFERENCE, graph.TUG_STATUS)

HULL_COLOUR = '#1f77b4'  # true hull fill (tab:blue); tests look for it in the frames
HULL_ALPHA = 0.6
TUG_COLOUR, LIMIT_COLOUR = '#333333', '#d62728'  # arrows: normal, near f_max


class AnimateError(RuntimeError):
    """The animation cannot be made; the message names the file or tool and why."""


@dataclass(frozen=True)
class Readout:
    """What the read-out shows at one step, every number from the bag's series."""

    t_s: float  # sim time (s)
    to_b_m: float  # |p - p_B|, horizontal distance of the true pose from berth B (m)
    to_b_deg: float  # ssa(psi - psi_B) (deg)
    tracking_m: float  # |p - p_d|, true pose against the reference (m)
    tracking_deg: float  # ssa(psi - psi_d) (deg)
    max_force_n: float  # largest delivered tug force (N)

    def values(self) -> list[str]:
        """The numbers of the read-out, one per line of READOUT_LABELS (which hold the units)."""
        return [f'{self.t_s:.1f}', f'{self.to_b_m:.3f}', f'{self.to_b_deg:+.2f}', f'{self.tracking_m:.3f}',
                f'{self.tracking_deg:+.2f}', f'{self.max_force_n:.3f}']


# The read-out's labels (drawn once, so a frame renders only the digits), one per value.
READOUT_LABELS = ('sim time    (s)', 'to B        (m)', '  heading (deg)', 'tracking    (m)', '  heading (deg)',
                  'largest push (N)')


def readout(s: dict[str, np.ndarray], target: np.ndarray, k: int) -> Readout:
    """The read-out at row k of the series: errors of the true pose (ship/state) against B and
    the reference."""
    eta, eta_d = s['eta'][k], s['eta_d'][k]
    return Readout(t_s=float(s['t'][k]),
                   to_b_m=math.hypot(eta[0] - target[0], eta[1] - target[1]),
                   to_b_deg=math.degrees(ssa(float(eta[2] - target[2]))),
                   tracking_m=math.hypot(eta[0] - eta_d[0], eta[1] - eta_d[1]),
                   tracking_deg=math.degrees(ssa(float(eta[2] - eta_d[2]))),
                   max_force_n=float(np.nanmax(s['force_delivered'][k], initial=0.0)))


def frame_stride(h: float, fps: float, speed: float) -> int:
    """Steps of h (s) per frame for sim time to advance `speed` (s per s of video) at fps
    frames per s; at least one."""
    return max(1, round(speed / (fps * h)))


def default_speed(duration_s: float, h: float, fps: float) -> float:
    """Sim seconds per video second for a clip of CLIP_S, at least a step per frame."""
    return max(duration_s / CLIP_S, fps * h)


def check_topics(bag_dir: Path, info: dict[str, Any]) -> None:
    missing = [bagseries.fq(t) for t in NEEDED if not info['counts'].get(bagseries.fq(t))]
    if missing:
        raise bag.BagError(f'{bag.mcap_file(bag_dir)}: no {", ".join(missing)} messages; the animation draws '
                           'the ship, its estimate, the reference and the tugs from them')


class Glyphs:
    """Monospace glyphs drawn once and pasted into frames: the read-out changes every frame, and
    matplotlib's text layout would cost more than all the rest of a frame."""

    CHARS = '0123456789.+-naif '  # what Readout.values() writes (nan, inf included)

    def __init__(self, size_pt: float, dpi: float) -> None:
        font = FontProperties(family='monospace', size=size_pt)
        probe = FigureCanvasAgg(Figure(dpi=dpi)).get_renderer()
        ten, _, _ = probe.get_text_width_height_descent('0' * 10, font, ismath=False)
        _, height, descent = probe.get_text_width_height_descent('Ag', font, ismath=False)
        self.width = round(ten / 10)  # advance of one character (px)
        self.height = math.ceil(height) + 2  # cell (px)
        self.baseline = self.height - math.ceil(descent) - 1  # the baseline's row in a cell, from its top
        n = len(self.CHARS)
        strip = Figure(figsize=(n * self.width / dpi, self.height / dpi), dpi=dpi)
        for i, c in enumerate(self.CHARS):
            strip.text(i / n, 1 - self.baseline / self.height, c, fontproperties=font, va='baseline')
        canvas = FigureCanvasAgg(strip)
        canvas.draw()
        cells = np.asarray(canvas.buffer_rgba())
        if cells.shape[:2] != (self.height, n * self.width):
            raise AnimateError(f'glyph strip drew {cells.shape[1]}x{cells.shape[0]} px, '
                               f'not {n * self.width}x{self.height}')
        self.cells = {c: cells[:, i * self.width:(i + 1) * self.width].copy() for i, c in enumerate(self.CHARS)}

    def paste(self, frame: np.ndarray, text: str, right: int, baseline: int) -> None:
        """Write text into frame (RGBA, rows top first), its last character ending at column
        `right`, its baseline on row `baseline` (px)."""
        top = baseline - self.baseline
        for i, c in enumerate(reversed(text)):
            end = right - i * self.width
            frame[top:top + self.height, end - self.width:end] = self.cells[c]


def _moving(artist: Any) -> Any:
    """An artist redrawn every frame (blitted), not part of the background."""
    artist.set_animated(True)
    return artist


class Scene:
    """The figure of one run, drawn once; each frame redraws only what moves (blitting)."""

    def __init__(self, s: dict[str, np.ndarray], sc: Any) -> None:
        self.s = s
        self.target = core_build.target(sc)
        start = core_build.start(sc)
        tugs = core_build.tugs(sc)
        self.n_tugs = s['force_delivered'].shape[1]
        if tugs.n != self.n_tugs:
            raise AnimateError(f'the stored scenario has {tugs.n} tugs but tugs/status reports {self.n_tugs}')
        self.contact = np.column_stack([tugs.contact_x, tugs.contact_y])  # body FRD (m)
        self.push = np.column_stack([np.cos(tugs.push_angle), np.sin(tugs.push_angle)])  # unit, body FRD
        self.f_max = tugs.f_max  # (N)

        self.fig = Figure(figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        static = self._map(sc, start)
        self._readout(static)
        self._bars()
        size = self._watch(sc)
        self._history(size)
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)
        width, height = self.canvas.get_width_height()
        if (width, height) != (WIDTH_PX, HEIGHT_PX):
            raise AnimateError(f'the figure drew {width}x{height} px, not {WIDTH_PX}x{HEIGHT_PX}')

    def _map(self, sc: Any, start: np.ndarray) -> list[Any]:
        """The map: map_ned, east to the right, north up, one scale for both (m per px)."""
        s = self.s
        ax = self.ax = self.fig.add_axes((0.05, 0.08, 0.47, 0.86))
        poses = np.vstack([p[np.all(np.isfinite(p), axis=1)] for p in (s['eta'], s['eta_d'], s['eta_hat'])]
                          + [start, self.target])
        lo, hi = poses[:, :2].min(axis=0) - MARGIN_M, poses[:, :2].max(axis=0) + MARGIN_M  # north, east (m)
        box = ax.get_position()
        wide = box.width * WIDTH_PX / (box.height * HEIGHT_PX)  # the axes' width over height (px/px)
        half = 0.5 * np.maximum(hi - lo, [(hi[1] - lo[1]) / wide, (hi[0] - lo[0]) * wide])  # (m)
        mid = 0.5 * (lo + hi)
        ax.set_xlim(mid[1] - half[1], mid[1] + half[1])  # east (m)
        ax.set_ylim(mid[0] - half[0], mid[0] + half[0])  # north (m)
        ax.set_aspect('equal', adjustable='box')
        ax.set_xlabel('y east (m)')
        ax.set_ylabel('x north (m)')
        ax.set_title(f'{sc.name}: berthing in map_ned, north up')
        ax.grid(alpha=0.3)
        ref = s['eta_d']
        static = [*ax.plot(ref[:, 1], ref[:, 0], ':', color='0.6', lw=0.8, label='reference path'),
                  *ax.fill(*hull(*self.target).T, facecolor='none', edgecolor='tab:green', ls=':', lw=1.5,
                           label='berth B'),
                  *ax.plot(start[1], start[0], 'o', color='tab:green', ms=5, mfc='none', label='A (start)')]
        ax.plot(self.target[1], self.target[0], '*', color='tab:green', ms=10)
        self.track = _moving(ax.add_line(Line2D([], [], color='navy', lw=1.0, label='track')))
        self.reference = _moving(ax.add_patch(Polygon(np.zeros((1, 2)), closed=True, facecolor='none',
                                                     edgecolor='0.35', ls='--', lw=1.0, label='reference pose')))
        self.ship = _moving(ax.add_patch(Polygon(np.zeros((1, 2)), closed=True, facecolor=HULL_COLOUR,
                                                alpha=HULL_ALPHA, edgecolor='none', label='ship (true)')))
        self.estimate = _moving(ax.add_patch(Polygon(np.zeros((1, 2)), closed=True, facecolor='none',
                                                    edgecolor='tab:purple', ls='--', lw=1.2,
                                                    label='estimate')))
        self.arrows = [_moving(ax.add_patch(FancyArrow(0, 0, 0, 0, width=0.05, head_width=0.2, head_length=0.18,
                                                      length_includes_head=True, color=TUG_COLOUR)))
                       for _ in range(self.n_tugs)]
        self.tug_dots = _moving(ax.add_line(Line2D([], [], ls='none', marker='o', ms=5, color=TUG_COLOUR)))
        self.labels = [_moving(ax.add_line(Line2D([], [], ls='none', marker=f'${i + 1}$', ms=7, color=TUG_COLOUR)))
                       for i in range(self.n_tugs)]  # mathtext markers: a cached path, cheaper than text
        self.map_artists = [self.track, self.reference, self.ship, self.estimate, *self.arrows, self.tug_dots,
                            *self.labels]
        return static

    def _readout(self, static: list[Any]) -> None:
        """Beside the map: the read-out (labels drawn once, the numbers every frame) and the legend."""
        self.glyphs = Glyphs(READOUT_PT, DPI)
        pitch = self.glyphs.height + 4  # between read-out lines (px)
        self.readout_at = [(READOUT_RIGHT_PX, READOUT_TOP_PX + i * pitch) for i in range(len(READOUT_LABELS))]
        for label, (_, row) in zip(READOUT_LABELS, self.readout_at, strict=True):
            self.fig.text(READOUT_LEFT_PX / WIDTH_PX, 1 - row / HEIGHT_PX, label, family='monospace',
                          fontsize=READOUT_PT, va='baseline')
        self.fig.legend(handles=[self.ship, self.estimate, self.reference, self.track,
                                 Line2D([], [], color=TUG_COLOUR, lw=2, label='tug push (length: force)'),
                                 Line2D([], [], color=LIMIT_COLOUR, lw=2, label=f'tug >= {NEAR_LIMIT:.0%} of f_max'),
                                 *static], loc='upper left', bbox_to_anchor=(0.555, 0.70), fontsize=8)

    def _bars(self) -> None:
        """Each tug's delivered force against its limit."""
        bars = self.bars_ax = self.fig.add_axes((0.60, 0.08, 0.16, 0.28))
        x = np.arange(self.n_tugs)
        self.bars = [_moving(b) for b in bars.bar(x, np.zeros(self.n_tugs), color=TUG_COLOUR, width=0.6)]
        bars.hlines(self.f_max, x - 0.4, x + 0.4, colors=LIMIT_COLOUR, lw=1.5, label='f_max')
        bars.set_xticks(x, [str(i + 1) for i in x])
        bars.set_xlabel('tug')
        bars.set_ylabel('delivered force (N)')
        bars.set_ylim(0.0, 1.15 * float(self.f_max.max()))
        bars.set_xlim(-0.6, self.n_tugs - 0.4)
        bars.grid(alpha=0.3, axis='y')
        bars.legend(loc='upper right', fontsize=8)

    def _watch(self, sc: Any) -> np.ndarray:
        """The watch circle: p - p_d in mm, north up, scaled to station keeping (or the whole
        run); |p - p_d| (mm) of every row."""
        s = self.s
        err = 1000.0 * (s['eta'][:, :2] - s['eta_d'][:, :2])  # north, east (mm)
        size: np.ndarray = np.hypot(err[:, 0], err[:, 1])
        keeping = np.isfinite(size) & (s['t'] >= float(sc['analysis.station_keeping_from_s']))
        radius = max(5.0, 1.25 * float(np.nanmax(size[keeping] if keeping.any() else size, initial=0.0)))  # (mm)
        self.err, self.radius = err, radius
        watch = self.watch_ax = self.fig.add_axes((0.81, 0.52, 0.17, 0.38))
        watch.set_xlim(-radius, radius)
        watch.set_ylim(-radius, radius)
        watch.set_aspect('equal', adjustable='box')
        watch.axhline(0.0, color='0.7', lw=0.8)
        watch.axvline(0.0, color='0.7', lw=0.8)
        for r in (radius / 2, radius / 1.25):
            watch.add_patch(Circle((0.0, 0.0), r, fill=False, color='0.7', lw=0.8))
        watch.set_title('tracking error p - p_d (mm)', fontsize=9)
        watch.set_xlabel('east (mm)', fontsize=8)
        watch.set_ylabel('north (mm)', fontsize=8)
        watch.tick_params(labelsize=7)
        self.trail = _moving(watch.add_line(Line2D([], [], color='navy', lw=0.8, alpha=0.6)))
        # The error now; hollow at the edge when beyond the scale.
        self.spot = _moving(watch.add_line(Line2D([], [], ls='none', marker='o', ms=6, color=HULL_COLOUR)))
        return size

    def _history(self, size: np.ndarray) -> None:
        """Distance to B and tracking error so far, against time (log scale)."""
        s = self.s
        self.to_b = np.hypot(s['eta'][:, 0] - self.target[0], s['eta'][:, 1] - self.target[1])  # (m)
        self.tracking = size / 1000.0  # (m)
        hist = self.hist_ax = self.fig.add_axes((0.83, 0.08, 0.15, 0.28))
        both = np.concatenate([self.to_b, self.tracking])
        both = both[np.isfinite(both) & (both > 0)]
        hist.set_xlim(0.0, max(float(s['t'][-1]), 1e-9))
        hist.set_ylim(max(1e-4, 0.5 * float(both.min(initial=1e-4))), 2.0 * float(both.max(initial=1.0)))
        hist.set_yscale('log')
        hist.set_xlabel('t (s)', fontsize=8)
        hist.set_ylabel('error (m)', fontsize=8)
        hist.tick_params(labelsize=7)
        hist.grid(alpha=0.3)
        self.to_b_line = _moving(hist.add_line(Line2D([], [], color=HULL_COLOUR, lw=1.0, label='to B')))
        self.tracking_line = _moving(hist.add_line(Line2D([], [], color='0.4', lw=0.8, label='tracking')))
        hist.legend(handles=[self.to_b_line, self.tracking_line], fontsize=7, loc='upper right')

    def pixel(self, east: float, north: float) -> tuple[float, float]:
        """Where a map_ned point is drawn: (column, row) in the frame, row 0 at the top (px)."""
        col, up = self.ax.transData.transform((east, north))
        return float(col), float(HEIGHT_PX - up)

    def draw(self, k: int) -> memoryview:
        """The frame of row k of the series (RGBA, rows top first), the track up to it."""
        s = self.s
        eta = s['eta'][k]
        track = slice(0, k + 1)
        self.track.set_data(s['eta'][track, 1], s['eta'][track, 0])
        self.ship.set_xy(hull(*eta))
        self.estimate.set_xy(hull(*s['eta_hat'][k]))
        self.reference.set_xy(hull(*s['eta_d'][k]))
        c, si = math.cos(eta[2]), math.sin(eta[2])
        rot = np.array([[c, -si], [si, c]])  # body FRD -> NED, eq. (2)
        contact = eta[:2] + self.contact @ rot.T  # NED (m)
        push = self.push @ rot.T
        force = np.nan_to_num(s['force_delivered'][k])  # (N)
        available = s['available'][k]
        dots = contact - 0.12 * push  # the tug sits just outside its contact point
        for i in range(self.n_tugs):
            length = ARROW_M_PER_N * max(0.0, float(force[i]))  # (m)
            colour = LIMIT_COLOUR if force[i] >= NEAR_LIMIT * self.f_max[i] else TUG_COLOUR
            tail = contact[i] - length * push[i]
            self.arrows[i].set_data(x=tail[1], y=tail[0], dx=length * push[i, 1], dy=length * push[i, 0])
            self.arrows[i].set_color(colour)
            self.arrows[i].set_visible(bool(available[i]) and length > 1e-3)
            self.labels[i].set_data([dots[i, 1] - 0.25 * push[i, 1]], [dots[i, 0] - 0.25 * push[i, 0]])
            self.labels[i].set_color(TUG_COLOUR if available[i] else '0.7')  # a lost tug: grey, no arrow
            self.bars[i].set_height(float(force[i]))
            self.bars[i].set_color(colour if available[i] else '0.7')
        self.tug_dots.set_data(dots[:, 1], dots[:, 0])
        trail = slice(max(0, k + 1 - TRAIL_FRAMES), k + 1)
        self.trail.set_data(self.err[trail, 1], self.err[trail, 0])
        e = self.err[k]  # north, east (mm)
        beyond = float(np.hypot(*e)) > self.radius
        if beyond:
            e = e * (0.97 * self.radius / float(np.hypot(*e)))  # at the edge, towards the error
        self.spot.set_data([e[1]], [e[0]])
        self.spot.set_markerfacecolor('none' if beyond else HULL_COLOUR)
        self.to_b_line.set_data(s['t'][track], self.to_b[track])
        self.tracking_line.set_data(s['t'][track], self.tracking[track])
        self.canvas.restore_region(self.background)
        for artist in self.map_artists:
            self.ax.draw_artist(artist)
        for b in self.bars:
            self.bars_ax.draw_artist(b)
        for artist in (self.trail, self.spot):
            self.watch_ax.draw_artist(artist)
        for artist in (self.to_b_line, self.tracking_line):
            self.hist_ax.draw_artist(artist)
        frame = np.asarray(self.canvas.buffer_rgba())  # the canvas itself: the numbers go straight in
        for value, (right, row) in zip(readout(s, self.target, k).values(), self.readout_at, strict=True):
            self.glyphs.paste(frame, value, right, row)
        return memoryview(self.canvas.buffer_rgba())


def ffmpeg_command(out: Path, fps: float) -> list[str]:
    exe = shutil.which('ffmpeg')
    if exe is None:
        raise AnimateError('ffmpeg not found on PATH: run scripts/tugdp setup (or apt-get install ffmpeg)')
    return [exe, '-hide_banner', '-loglevel', 'error', '-y', '-f', 'rawvideo', '-pix_fmt', 'rgba',
            '-s', f'{WIDTH_PX}x{HEIGHT_PX}', '-r', f'{fps:g}', '-i', '-', '-c:v', 'libx264', '-preset', 'ultrafast',
            '-crf', '23', '-pix_fmt', 'yuv420p', '-movflags', '+faststart', '-f', 'mp4', str(out)]


def animate(bag_dir: Path, out: Path, fps: float | None = None, speed: float | None = None) -> Path:
    """Draw the run of bag_dir into out (.mp4 or .gif); returns out. `speed`: sim seconds per
    second of video (default: a clip of CLIP_S)."""
    gif = out.suffix.lower() == '.gif'
    if out.suffix.lower() not in ('.mp4', '.gif'):
        raise AnimateError(f'{out}: the animation is written as .mp4 or .gif')
    fps = fps or (GIF_FPS if gif else FPS)
    if fps <= 0 or (speed is not None and speed <= 0):
        raise AnimateError(f'--fps ({fps}) and --speed ({speed}) must be > 0')
    if gif:
        try:
            from PIL import Image
        except ImportError:
            raise AnimateError(f'{out}: a GIF needs Pillow, which this environment lacks; '
                               'write an .mp4 instead') from None
    else:
        cmd = ffmpeg_command(out.with_name(out.name + '.part'), fps)
    sc, _ = bagseries.read_scenario(bag_dir)
    h = float(sc['run.control_period_s'])  # (s)
    stride = frame_stride(h, fps, speed or default_speed(core_build.steps(sc) * h, h, fps))
    s, info = bagseries.read_series(bag_dir, only=NEEDED, stride=stride)  # a row per frame
    check_topics(bag_dir, info)
    scene = Scene(s, sc)
    out.parent.mkdir(parents=True, exist_ok=True)
    if gif:
        n = s['t'].size

        def rgb(k: int) -> Any:
            return Image.frombuffer('RGBA', (WIDTH_PX, HEIGHT_PX), bytes(scene.draw(k))).convert('RGB')

        # One palette for every frame, from four frames side by side (the drawing has few colours).
        samples = [rgb(k) for k in sorted({0, n // 3, 2 * n // 3, n - 1})]
        mosaic = Image.new('RGB', (WIDTH_PX * len(samples), HEIGHT_PX))
        for i, im in enumerate(samples):
            mosaic.paste(im, (i * WIDTH_PX, 0))
        palette = mosaic.quantize(colors=255, method=Image.Quantize.FASTOCTREE)
        frames = (rgb(k).quantize(palette=palette, dither=Image.Dither.NONE) for k in range(n))  # drawn as written
        tmp = out.with_name(out.name + '.part')
        next(frames).save(tmp, format='GIF', save_all=True, append_images=frames, duration=round(1000 / fps), loop=0)
        tmp.replace(out)
        return out
    part = Path(cmd[-1])
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdin is not None and proc.stderr is not None
    try:
        for k in range(s['t'].size):
            proc.stdin.write(scene.draw(k))
        proc.stdin.close()
    except BrokenPipeError:
        pass
    err = proc.stderr.read().decode(errors='replace').strip()
    if proc.wait() != 0:
        part.unlink(missing_ok=True)
        raise AnimateError(f'ffmpeg failed writing {out} (exit {proc.returncode}): {err}')
    part.replace(out)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='animate', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('bag', type=Path, help='rosbag2 folder (or .mcap) of a tugdp run')
    ap.add_argument('--out', type=Path, help='.mp4 or .gif to write (default: BAG/../berthing.mp4)')
    ap.add_argument('--fps', type=float, help=f'frames per second (default: {FPS}, {GIF_FPS} for a GIF)')
    ap.add_argument('--speed', type=float, metavar='X',
                    help=f'sim seconds per second of video (default: the run in a {CLIP_S:g} s clip)')
    a = ap.parse_args(argv)
    out = a.out or a.bag.resolve().parent / 'berthing.mp4'
    try:
        animate(a.bag, out, a.fps, a.speed)
    except (bag.BagError, AnimateError) as exc:
        print(f'tugdp animate: {exc}', file=sys.stderr)
        return 2
    print(out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
