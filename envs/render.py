"""Top-down frames of one ship of a batch: a map of the whole track, two zooms (ship and gear, track up), weather
arrows, and a panel of rudder, rpm, thruster force vector and shaft torque ratio.

What a frame shows:
* the map (north up, east right, m): the track and its corridor with a warp's length around them (a fixed view), the
  ship's outline, warp and gear (an arrow for the paper's constant pull), the **trail** of the past path of ship
  (orange) and gear (brown), the overlays (below) and, in its top-left corner, the wind, wave and current arrows:
  each arrow points where the weather **goes to**, its label gives the magnitude and the direction it comes **from**
  (degrees clockwise from north, the configs' convention: ``wind_from_deg`` 330 draws an arrow pointing to 150 deg,
  labelled "from 330°"). A legend names the lines.
* two zooms with a true scale (a scale bar) turned **track up** (the active leg's course up, starboard right):
  around the ship (+-0.75 ship lengths) and around the gear (+-30 m), each with the track line, the trails and the
  overlays, titled with that point's cross-track error ``e`` (m, + to starboard), so a 2-5 m error is several pixels
  there (the gear's zoom: about 2.7 px a metre) while it is below one pixel on a 3-4 km map.
* overlays: named (north, east) paths set on the environment (``env.unwrapped.set_overlay(name, north_m, east_m)``,
  envs.overlays), drawn in the map and both zooms with their names in the map's lower right; cleared at reset. A
  controller's predicted path goes there (agents.enjoy draws the MPC's plan of ship and gear).

One frame shows the state after one control interval (call ``render()`` after every step: a video of an
episode has one frame per interval, played at ``metadata["render_fps"]`` = 10 frames per second, ten
times real time with the trawler's 1 s interval). The trail is the positions at the frames drawn since the
episode started, so it is the past path when every step is rendered (a frame every k steps gives a path with a
point every k steps).

Speed: the figure and its artists are made once. The static parts (axes, ticks, the map's track and corridor,
legend, labels, scale bars) are drawn once into a background; each frame restores it and draws only the moving
artists on it (blitting on Matplotlib's Agg canvas; the zooms move their contents, not their axes). The numbers
drawn every frame (title, weather, bars, thruster, cross-track errors) are ``Readout`` texts in a monospace font,
stamped from glyphs matplotlib rendered once (text was most of a frame's cost, per glyph). What a frame
costs is measured by ``python -m envs.bench --json`` (``render_ms_cpu_median``, ``render_ms_wall_median``), whose
figure, with the machine's load, the README's Throughput section gives; no other place claims a number. Every
ship of a batch shares the track, so one renderer draws any of them.

Frames are drawn into an RGB array (no display, no pyplot state), which is ``render_mode="rgb_array"``.
``"human"`` shows the same frames in a pyplot window when the session has an interactive backend and a
display; without one (a headless machine, where matplotlib falls back to Agg) it warns once (a plain
UserWarning, no terminal colour codes) and only draws, so a run does not fail for want of a screen.
"""
from __future__ import annotations

import math
import os
import sys
import warnings
from dataclasses import dataclass
from typing import Callable, Iterable, Optional

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Polygon, Rectangle
from matplotlib.text import Text
from matplotlib.transforms import IdentityTransform

from ship import units
from ship.model import ENV_IDX, IDX
from ship.trawl import ConstantPullTrawl

from .kernel import OUT_IDX
from .overlays import MAX_OVERLAYS, Overlays, Trail

_NON_INTERACTIVE = ("agg", "pdf", "ps", "svg", "pgf", "cairo", "template")

Projection = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]  # (north, east) m -> axes (x, y)


def ship_outline(lpp: float, beam: float) -> np.ndarray:
    """Waterline outline in body axes ((x forward, y starboard), m): pointed bow, full stern."""
    half = 0.5 * beam
    x = np.array([0.5, 0.36, 0.15, -0.42, -0.5, -0.5, -0.42, 0.15, 0.36]) * lpp
    y = np.array([0.0, 0.75, 1.0, 1.0, 0.85, -0.85, -1.0, -1.0, -0.75]) * half
    return np.column_stack([x, y])


def _to_earth(points: np.ndarray, north: float, east: float, psi: float) -> tuple[np.ndarray, np.ndarray]:
    """Body-axis points (x ahead, y starboard; m) of a ship at (north, east) heading ``psi`` (rad): (north, east), m."""
    c, s = math.cos(psi), math.sin(psi)
    return north + points[:, 0] * c - points[:, 1] * s, east + points[:, 0] * s + points[:, 1] * c


def _display_available() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def map_extent(points: np.ndarray, margin: float) -> tuple[float, float, float, float]:
    """(east min, east max, north min, north max) of the waypoints (north, east) with ``margin`` m around them."""
    return (points[:, 1].min() - margin, points[:, 1].max() + margin, points[:, 0].min() - margin, points[:, 0].max() + margin)


def compass_deg(east: float, north: float) -> int:
    """The compass direction of the vector (east, north): whole degrees clockwise from north, 0-359."""
    return round(math.degrees(math.atan2(east, north))) % 360


def map_projection(north: np.ndarray, east: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The map's axes: x east, y north (m)."""
    return east, north


def track_up_projection(north0: float, east0: float, course: float) -> Projection:
    """Axes of a zoom centred on (north0, east0) (m) and turned so that ``course`` (rad) points up: x the distance to
    starboard of that course, y the distance along it (m, true scale)."""
    c, s = math.cos(course), math.sin(course)

    def project(north: np.ndarray, east: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        dn, de = np.asarray(north) - north0, np.asarray(east) - east0
        return de * c - dn * s, dn * c + de * s

    return project


def nice_length(limit: float) -> float:
    """The largest 1, 2 or 5 x 10^k not above ``limit`` (> 0): a scale bar's length."""
    k = math.floor(math.log10(limit))
    return max(m * 10.0 ** k for m in (1.0, 2.0, 5.0) if m * 10.0 ** k <= limit)


# The look of a frame: figure fractions (left, bottom, width, height), colours, line widths and font sizes. What
# a frame shows (positions, directions, lengths, values) is computed in the methods below.
MAP_AXES = (0.075, 0.07, 0.44, 0.86)
ZOOM_AXES = {"ship": (0.555, 0.525, 0.205, 0.375), "gear": (0.555, 0.07, 0.205, 0.375)}
BAR_AXES = (0.80, 0.855, 0.18, 0.035)  # the first bar; the next ones BAR_STEP lower
BAR_STEP = 0.12
THRUSTER_AXES = (0.80, 0.07, 0.18, 0.42)
TITLE_AT = (0.075, 0.955)
FONT = {"title": 9, "label": 8, "tick": 7, "weather": 7, "legend": 6, "zoom": 7}
TRACK = {"color": "tab:blue", "lw": 1.2, "ls": "-", "zorder": 2}
CORRIDOR = {"color": "tab:blue", "lw": 0.8, "ls": ":", "zorder": 2}
HULL = {"fc": "tab:orange", "ec": "k", "lw": 0.8, "zorder": 5}
PANEL_HULL = {"fc": "0.85", "ec": "k", "lw": 0.6}
WARP = {"color": "0.3", "lw": 0.8, "ls": "-", "zorder": 4}
GEAR = {"color": "0.2", "ms": 6, "marker": "s", "ls": "none", "zorder": 4.5}
SHIP_TRAIL = {"color": "#ff7f0e", "lw": 1.6, "ls": "-", "zorder": 3.2}  # tab:orange, the hull's colour
GEAR_TRAIL = {"color": "#8c564b", "lw": 1.6, "ls": "-", "zorder": 3.1}  # tab:brown
OVERLAY = {"lw": 1.2, "ls": "-", "marker": "o", "ms": 2.0, "zorder": 6}  # over the hull: a plan starts under it
OVERLAY_COLOURS = ("#e377c2", "#bcbd22", "#1f1f9f", "#17becf")  # slot k of envs.overlays: pink, olive, navy, cyan
ARROW = {"arrowstyle": "-|>", "mutation_scale": 10, "shrinkA": 0.0, "shrinkB": 0.0}
WEATHER = (("tab:green", "wind, m/s"), ("tab:cyan", "waves Hs, m"), ("tab:purple", "current, m/s"))
WEATHER_HEADER = "weather: arrows go to"
WEATHER_AT = {"x": 0.1, "header": 0.04, "top": 0.17, "row": 0.15, "text_dx": 0.08, "text_dy": 0.03}  # of the view's half-width
SCALE_BAR = {"color": "k", "lw": 2.0}
BAR_COLOUR, OVER_COLOUR, THRUST_COLOUR, PULL_COLOUR = "tab:blue", "tab:red", "tab:red", "0.3"
VIEW_MARGIN_WARPS = 1.1  # the map shows the track, its corridor and this many warp lengths around them
ARROW_HALF_LENGTH = 0.06  # weather arrows: half-length, of the view's half-width
SHIP_ZOOM_HALF_WIDTH_LPP = 0.75  # the ship's zoom: half its width, in ship lengths
GEAR_ZOOM_HALF_WIDTH_M = 30.0  # the gear's zoom: half its width, m
SCALE_BAR_FRACTION = 0.4  # a zoom's scale bar: at most this fraction of its width
THRUST_ARROW_SCALE = 0.45  # the thruster arrow at T_max, in ship lengths (the panel's hull is 1 long)
PULL_ARROW_WARPS = 0.4  # the paper's pull arrow, in warp lengths
TORQUE_AXIS_MAX = 1.3  # Q / Q_rated at the end of the torque bar


def _arrow(colour: str, lw: float = 1.5) -> FancyArrowPatch:
    return FancyArrowPatch((0.0, 0.0), (0.0, 0.0), color=colour, lw=lw, animated=True, **ARROW)


READOUT_FONT = "DejaVu Sans Mono"  # the numbers drawn every frame (matplotlib ships it): one advance per character
STAMP_PAD = 2  # px of a glyph's cell around its advance (side bearings, the degree sign)


class GlyphStamps:
    """The alpha masks of single characters of READOUT_FONT at one size, each rendered once by matplotlib onto a
    transparent canvas, and strings stamped from them: a monospace font gives every character the same whole-pixel
    advance (matplotlib's hinting), so a string is its characters' masks side by side. (Drawing a Text costs about
    1.5 ms and 0.3 ms a glyph on this machine's loaded cores: most of a frame, before; a stamp is array copies.)"""

    def __init__(self, size_pt: float, dpi: float) -> None:
        self.prop = FontProperties(family=READOUT_FONT, size=size_pt)
        self.dpi = dpi
        measure = FigureCanvasAgg(Figure(dpi=dpi)).get_renderer()
        one = measure.get_text_width_height_descent("0", self.prop, False)[0]
        many = measure.get_text_width_height_descent("0" * 21, self.prop, False)[0]
        self.advance = int(round((many - one) / 20))
        _, height, descent = measure.get_text_width_height_descent("Ag|°_", self.prop, False)
        self.height, self.descent = float(height), float(descent)  # px, of a line of text (matplotlib's layout box)
        self.baseline = STAMP_PAD + math.ceil(descent)  # rows of a cell below the baseline
        self.rows = self.baseline + math.ceil(height - descent) + STAMP_PAD
        self._masks: dict[str, np.ndarray] = {}

    def mask(self, ch: str) -> np.ndarray:
        """(rows, advance + 2 pad) coverage of ``ch`` in [0, 1], top row first, its pen at column ``STAMP_PAD``."""
        if ch not in self._masks:
            width = self.advance + 2 * STAMP_PAD
            fig = Figure(figsize=(width / self.dpi, self.rows / self.dpi), dpi=self.dpi)
            fig.patch.set_alpha(0.0)
            canvas = FigureCanvasAgg(fig)
            fig.text(STAMP_PAD, self.baseline, ch, fontproperties=self.prop, color="k", transform=IdentityTransform())
            canvas.draw()
            self._masks[ch] = np.asarray(canvas.buffer_rgba())[:, :, 3].astype(np.float32) / 255.0
        return self._masks[ch]

    def stamp(self, text: str) -> np.ndarray:
        """(rows, len(text) x advance + 2 pad) coverage of ``text``, its pen starting at column ``STAMP_PAD``."""
        out = np.zeros((self.rows, len(text) * self.advance + 2 * STAMP_PAD), np.float32)
        for k, ch in enumerate(text):
            if not ch.isspace():
                cell = out[:, k * self.advance:k * self.advance + self.advance + 2 * STAMP_PAD]
                np.maximum(cell, self.mask(ch), out=cell)
        return out


_STAMPS: dict[tuple[float, float], GlyphStamps] = {}


def glyph_stamps(size_pt: float, dpi: float) -> GlyphStamps:
    """The process's GlyphStamps of a size (points) and resolution (dots per inch)."""
    key = (float(size_pt), float(dpi))
    if key not in _STAMPS:
        _STAMPS[key] = GlyphStamps(*key)
    return _STAMPS[key]


class Readout(Text):
    """A Text drawn as a stamp of cached glyphs (GlyphStamps) in READOUT_FONT: the numbers a frame redraws every time.
    ``set_text``, colour, alpha, ``ha`` (left, center, right) and ``va`` (baseline, bottom, center, top) as a Text;
    no rotation, no clipping, one line."""

    def draw(self, renderer) -> None:
        text = self.get_text()
        if not self.get_visible() or not text:
            return
        stamps = glyph_stamps(self.get_fontsize(), self.figure.dpi)
        coverage = stamps.stamp(text)
        x, y = self.get_transform().transform(self.get_unitless_position())
        width = len(text) * stamps.advance
        x -= {"left": 0.0, "center": 0.5 * width, "right": width}[self.get_horizontalalignment()]
        y += {"baseline": 0.0, "bottom": stamps.descent, "top": stamps.descent - stamps.height,
              "center": stamps.descent - 0.5 * stamps.height}.get(self.get_verticalalignment(), 0.0)
        r, g, b, a = to_rgba(self.get_color(), self.get_alpha())
        image = np.empty(coverage.shape + (4,), np.uint8)
        image[..., 0], image[..., 1], image[..., 2] = round(255 * r), round(255 * g), round(255 * b)
        image[..., 3] = np.round(255.0 * a * coverage)
        gc = renderer.new_gc()
        renderer.draw_image(gc, round(x) - STAMP_PAD, round(y) - stamps.baseline, image[::-1])  # rows bottom up
        gc.restore()
        self.stale = False


def _readout(parent, x: float, y: float, **props) -> Readout:
    """A Readout added to ``parent`` (an Axes, or the Figure with figure coordinates)."""
    if isinstance(parent, Figure):
        props.setdefault("transform", parent.transFigure)
    text = Readout(x, y, "", **props)
    parent.add_artist(text)
    return text


@dataclass
class Snapshot:
    """What the views of one frame draw, earth frame (north, east; m): the ship's outline and towing point, the gear
    (None without a towed gear), the constant pull's arrow end (None unless the paper's pull), the trail rows
    (envs.overlays.Trail.rows) and the overlays (name -> (north, east))."""

    hull: tuple[np.ndarray, np.ndarray]
    tow: tuple[float, float]
    gear: Optional[tuple[float, float]]
    pull_end: Optional[tuple[float, float]]
    trail: np.ndarray
    overlays: dict[str, tuple[np.ndarray, np.ndarray]]


class SeaView:
    """The moving artists of one view of the sea (the map or a zoom) on its axes: hull, warp, gear, the constant pull's
    arrow, the two trails and MAX_OVERLAYS overlay lines; a zoom also moves the track and corridor (``moving_track``:
    (track (north, east), corridor edges (north, east) with NaN breaks))."""

    def __init__(self, ax, outline: np.ndarray, animate: Callable, moving_track=None) -> None:
        self.ax = ax
        self.hull = animate(Polygon(outline[:, ::-1], closed=True, **HULL))
        ax.add_patch(self.hull)
        self.warp = animate(ax.plot([], [], **WARP)[0])
        self.gear = animate(ax.plot([], [], **GEAR)[0])
        self.pull = animate(_arrow(PULL_COLOUR, 1.0))
        ax.add_patch(self.pull)
        self.ship_trail = animate(ax.plot([], [], **SHIP_TRAIL)[0])
        self.gear_trail = animate(ax.plot([], [], **GEAR_TRAIL)[0])
        self.overlays = [animate(ax.plot([], [], color=c, **OVERLAY)[0]) for c in OVERLAY_COLOURS]
        self.moving_track = moving_track
        if moving_track is not None:
            self.track = animate(ax.plot([], [], **TRACK)[0])
            self.edges = animate(ax.plot([], [], **CORRIDOR)[0])

    def update(self, snap: Snapshot, project: Projection) -> None:
        """Put the artists where the snapshot's things are, through ``project``."""
        self.hull.set_xy(np.column_stack(project(*snap.hull)))
        tow = project(*snap.tow)
        self.warp.set_visible(snap.gear is not None)
        self.gear.set_visible(snap.gear is not None)
        if snap.gear is not None:
            gx, gy = project(*snap.gear)
            self.warp.set_data([tow[0], gx], [tow[1], gy])
            self.gear.set_data([gx], [gy])
        self.pull.set_visible(snap.pull_end is not None)
        if snap.pull_end is not None:
            self.pull.set_positions(tow, project(*snap.pull_end))
        rows = snap.trail
        self.ship_trail.set_data(*project(rows[:, 0], rows[:, 1]))
        self.gear_trail.set_visible(snap.gear is not None)
        self.gear_trail.set_data(*project(rows[:, 2], rows[:, 3]))
        paths = list(snap.overlays.values())
        for k, line in enumerate(self.overlays):
            line.set_visible(k < len(paths))
            if k < len(paths):
                line.set_data(*project(*paths[k]))
        if self.moving_track is not None:
            (tn, te), (cn, ce) = self.moving_track
            self.track.set_data(*project(tn, te))
            self.edges.set_data(*project(cn, ce))


@dataclass
class Zoom:
    """A track-up zoom: its view, its half-width (m) and which point it follows ("ship" or "gear")."""

    name: str
    view: SeaView
    half_width: float
    title: object
    scale_m: float


class Renderer:
    """Draws ship ``i`` of a TrackKeepingCore; ``draw(i)`` returns an (H, W, 3) uint8 array. ``overlays``: the paths
    to draw (the environment's envs.overlays.Overlays; a renderer of its own has none until set)."""

    BARS = ("rudder (deg)", "rpm", "torque Q/Q_rated")

    def __init__(self, core, human: bool = False, size_px: tuple[int, int] = (800, 500),
                 overlays: Optional[Overlays] = None) -> None:
        self.core = core
        m = core.model
        self.fig = Figure(figsize=(size_px[0] / 100, size_px[1] / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.fig)
        self.outline = ship_outline(m.lpp, m.beam)
        self.overlays = overlays if overlays is not None else Overlays(core.n)
        self.trails: dict[int, Trail] = {}
        self.has_gear = m.trawl is not None and not isinstance(m.trawl, ConstantPullTrawl)
        self.human = human
        self._window = None
        self._warned = False
        self._background = None
        self._moving: list = []
        self._build_map()
        self._build_zooms()
        self._build_panel()

    # ------------------------------------------------------------------ the figure, made once
    def _animated(self, artist):
        artist.set_animated(True)
        self._moving.append(artist)
        return artist

    def _corridor_polyline(self) -> tuple[np.ndarray, np.ndarray]:
        """Both corridor edges, segment by segment, as one (north, east) polyline with NaN breaks (m)."""
        rows = []
        for a, b in self.corridor_edges:
            for p, q in zip(a, b):
                rows += [p, q, (np.nan, np.nan)]
        pts = np.array(rows)
        return pts[:, 0], pts[:, 1]

    def _build_map(self) -> None:
        core, m = self.core, self.core.model
        warp = m.trawl.warp_length if m.trawl is not None else 300.0
        west, east, south, north = map_extent(core.track.points, core.corridor + VIEW_MARGIN_WARPS * warp)
        half = 0.5 * max(east - west, north - south)  # a square view: the axes' aspect is equal
        ce, cn = 0.5 * (west + east), 0.5 * (south + north)
        ax = self.fig.add_axes(MAP_AXES)
        self.ax = ax
        t, w = core.track, core.corridor
        ax.plot(t.points[:, 1], t.points[:, 0], **TRACK)
        normal = np.column_stack([-t.column["sin"], t.column["cos"]])  # (north, east) to starboard of each segment
        self.corridor_edges = []
        for side in (-1.0, 1.0):  # corridor edges, segment by segment
            a, b = t.points[:-1] + side * w * normal, t.points[1:] + side * w * normal
            self.corridor_edges.append((a, b))
            ax.plot(np.stack([a[:, 1], b[:, 1]]), np.stack([a[:, 0], b[:, 0]]), **CORRIDOR)
        ax.set_xlim(ce - half, ce + half)
        ax.set_ylim(cn - half, cn + half)
        ax.set_aspect("equal")
        ax.set_xlabel("east (m)", fontsize=FONT["label"])
        ax.set_ylabel("north (m)", fontsize=FONT["label"])
        ax.tick_params(labelsize=FONT["tick"])
        self.view = (ce - half, cn + half, half)  # left, top, half-width
        self.map = SeaView(ax, self.outline, self._animated)
        self.hull, self.warp, self.gear, self.pull = self.map.hull, self.map.warp, self.map.gear, self.map.pull
        proxies = [Line2D([], [], **{k: v for k, v in style.items() if k != "zorder"}) for style in
                   (TRACK, CORRIDOR, SHIP_TRAIL, GEAR_TRAIL)]
        ax.legend(proxies, ["track", "corridor", "ship's trail", "gear's trail"], loc="lower left",
                  fontsize=FONT["legend"], framealpha=0.8)
        self.overlay_labels = [self._animated(_readout(ax, 0.98, 0.03 + 0.045 * k, color=c, fontsize=FONT["legend"],
                                                       ha="right", transform=ax.transAxes))
                               for k, c in enumerate(OVERLAY_COLOURS)]
        self.title = self._animated(_readout(self.fig, *TITLE_AT, fontsize=FONT["title"]))
        self._build_weather()

    def _build_weather(self) -> None:
        """The weather block in the map's top-left corner: a header, per row a static label, an arrow and its value."""
        ax = self.ax
        left, top, half = self.view
        ax.text(left + 0.5 * WEATHER_AT["x"] * half, top - WEATHER_AT["header"] * half, WEATHER_HEADER, fontsize=FONT["weather"], va="center")
        self.weather_arrows, self.weather_values, self.weather_at = [], [], []
        for row, (colour, label) in enumerate(WEATHER):
            x0, y0 = left + WEATHER_AT["x"] * half, top - (WEATHER_AT["top"] + WEATHER_AT["row"] * row) * half
            self.weather_at.append((x0, y0))
            tx, ty = x0 + WEATHER_AT["text_dx"] * half, WEATHER_AT["text_dy"] * half
            ax.text(tx, y0 + ty, label, fontsize=FONT["weather"], color=colour, va="center")
            arrow = self._animated(_arrow(colour))
            ax.add_patch(arrow)
            self.weather_arrows.append(arrow)
            self.weather_values.append(self._animated(_readout(ax, tx, y0 - ty, fontsize=FONT["weather"], color=colour,
                                                               va="center")))

    def _build_zooms(self) -> None:
        """The ship's and the gear's zoom: fixed axes around (0, 0), true scale, a scale bar; the contents move."""
        t = self.core.track
        moving_track = ((t.points[:, 0], t.points[:, 1]), self._corridor_polyline())
        halves = {"ship": SHIP_ZOOM_HALF_WIDTH_LPP * self.core.model.lpp, "gear": GEAR_ZOOM_HALF_WIDTH_M}
        width_px, height_px = self.fig.get_size_inches() * self.fig.dpi
        self.zooms: list[Zoom] = []
        self.zoom_axes = {}
        for name, rect in ZOOM_AXES.items():
            ax = self.fig.add_axes(rect)
            self.zoom_axes[name] = ax
            hw = halves[name]
            hh = hw * (rect[3] * height_px) / (rect[2] * width_px)  # equal scale in x and y
            ax.set_xlim(-hw, hw)
            ax.set_ylim(-hh, hh)
            ax.set_xticks([])
            ax.set_yticks([])
            if name == "gear" and not self.has_gear:
                ax.text(0.5, 0.5, "no towed gear", ha="center", va="center", fontsize=FONT["zoom"], transform=ax.transAxes)
                continue
            ax.text(0.0, 1.03, f"{name}, track up", fontsize=FONT["zoom"], transform=ax.transAxes)  # static
            title = self._animated(_readout(ax, 1.0, 1.03, fontsize=FONT["zoom"], ha="right", transform=ax.transAxes))
            scale = nice_length(SCALE_BAR_FRACTION * 2 * hw)
            x0, y0 = -hw + 0.1 * hw, -hh + 0.1 * hh
            ax.plot([x0, x0 + scale], [y0, y0], **SCALE_BAR)
            ax.text(x0 + 0.5 * scale, y0 + 0.05 * hh, f"{scale:g} m", ha="center", va="bottom", fontsize=FONT["legend"])
            view = SeaView(ax, self.outline, self._animated, moving_track)
            self.zooms.append(Zoom(name, view, hw, title, scale))
        self.zoom_titles = [z.title for z in self.zooms]

    def _build_panel(self) -> None:
        m = self.core.model
        limits = [(-math.degrees(m.limits.rudder_max), math.degrees(m.limits.rudder_max)),
                  (0.0, units.rps_to_rpm(m.limits.n_max)), (0.0, TORQUE_AXIS_MAX)]
        self.bars, self.bar_titles, self.bar_axes = [], [], []
        left, bottom, width, height = BAR_AXES
        for k, (lo, hi) in enumerate(limits):
            ax = self.fig.add_axes((left, bottom - BAR_STEP * k, width, height))
            self.bar_axes.append(ax)
            if k == 2:
                ax.axvline(1.0, color="k", lw=1)  # rated torque
            ax.set_xlim(lo, hi)
            ax.set_ylim(-0.5, 0.5)
            ax.set_yticks([])
            ax.tick_params(labelsize=FONT["tick"])
            bar = self._animated(Rectangle((0.0 if lo < 0 else lo, -0.4), 0.0, 0.8, color=BAR_COLOUR))
            ax.add_patch(bar)
            self.bars.append(bar)
            ax.text(0.0, 1.15, self.BARS[k], fontsize=FONT["label"], transform=ax.transAxes)
            self.bar_titles.append(self._animated(_readout(ax, 1.0, 1.15, fontsize=FONT["label"], ha="right",
                                                           transform=ax.transAxes)))
        ax = self.fig.add_axes(THRUSTER_AXES)
        ax.add_patch(Polygon(self.outline[:, ::-1] / m.lpp, closed=True, **PANEL_HULL))  # (starboard, ahead) axes
        ax.set_xlim(-0.6, 0.6)
        ax.set_ylim(-0.6, 0.6)
        ax.set_aspect("equal")
        ax.axis("off")
        self.thrust_arrow = self._animated(_arrow(THRUST_COLOUR))
        ax.add_patch(self.thrust_arrow)
        ax.text(0.0, 1.14, "thruster", fontsize=FONT["label"], transform=ax.transAxes)  # its value below it: the
        self.thrust_title = self._animated(_readout(ax, 0.0, 1.02, fontsize=FONT["label"],  # column is narrow
                                                    transform=ax.transAxes))

    # ------------------------------------------------------------------ one frame
    def forget(self, ships: Optional[Iterable[int]] = None) -> None:
        """Ships starting a new episode: their trails restart (None: every ship's)."""
        for i in list(self.trails) if ships is None else ships:
            self.trails.pop(int(i), None)

    def draw(self, i: int) -> np.ndarray:
        """The frame of ship ``i`` after the last step or reset."""
        if self._background is None:  # the static figure, drawn once (animated artists are left out)
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
        self._update(i)
        self.canvas.restore_region(self._background)
        for artist in self._moving:
            if artist.get_visible():
                self.fig.draw_artist(artist)
        frame = np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()
        if self.human:
            self._show(frame)
        return frame

    def snapshot(self, i: int) -> Snapshot:
        """Ship ``i``'s things to draw, earth frame; records its trail."""
        core, m = self.core, self.core.model
        s = core.state[i]
        north, east, psi = s[IDX["x"]], s[IDX["y"]], s[IDX["psi"]]
        gear = (float(s[IDX["gear_x"]]), float(s[IDX["gear_y"]])) if self.has_gear else None
        tow = (north + m.trawl.x_tow * math.cos(psi), east + m.trawl.x_tow * math.sin(psi)) if m.trawl is not None else (north, east)
        pull_end = None
        if m.trawl is not None and not self.has_gear:  # the paper's pull along -x: no gear position to draw
            length = PULL_ARROW_WARPS * m.trawl.warp_length
            pull_end = (tow[0] - length * math.cos(psi), tow[1] - length * math.sin(psi))
        trail = self.trails.setdefault(i, Trail())
        trail.record(int(core.steps[i]), (north, east) + (gear if gear is not None else (np.nan, np.nan)))
        return Snapshot(_to_earth(self.outline, north, east, psi), tow, gear, pull_end, trail.rows, self.overlays.of(i))

    def _update(self, i: int) -> None:
        core = self.core
        snap = self.snapshot(i)
        self.map.update(snap, map_projection)
        for k, label in enumerate(self.overlay_labels):
            names = list(snap.overlays)
            label.set_visible(k < len(names))
            label.set_text(names[k] if k < len(names) else "")
        self._zooms(i, snap)
        bf = core.weather.beaufort[core.weather.scenario[i]]
        self.title.set_text(f"ship {i}  t {core.steps[i] * core.dt:.0f} s  BF {bf if bf >= 0 else '-'}  "
                            f"{units.ms_to_knots(core.signal('u_water', i)):.2f} kn water  e {core.out[i, OUT_IDX['cross_track']]:.0f} m")
        self._weather(core.weather.env[i])
        self._panel(core.state[i], core.signal("shaft_torque_ratio", i))

    def _zooms(self, i: int, snap: Snapshot) -> None:
        """Each zoom centred on its point, its leg's course up, titled with the point's cross-track error."""
        core, s = self.core, self.core.state[i]
        course = self.core.track.column["course"]
        for zoom in self.zooms:
            if zoom.name == "ship":
                centre, leg, error = (s[IDX["x"]], s[IDX["y"]]), core.segment[i], core.out[i, OUT_IDX["ship_cross_track"]]
            else:
                centre, leg, error = snap.gear, core.gear_segment[i], core.out[i, OUT_IDX["gear_cross_track"]]
            zoom.view.update(snap, track_up_projection(centre[0], centre[1], course[leg]))
            zoom.title.set_text(f"e {error:+.1f} m")  # text costs per glyph: only the number is drawn per frame

    def _weather(self, env: np.ndarray) -> None:
        """Arrows pointing where wind, waves and current go, in the map's top-left corner, labelled with the
        magnitude and the direction they come from (deg clockwise from north)."""
        length = ARROW_HALF_LENGTH * self.view[2]
        cn, ce = env[ENV_IDX["current_north"]], env[ENV_IDX["current_east"]]
        items = [(env[ENV_IDX["wind_from"]] + math.pi, env[ENV_IDX["wind_speed"]]),
                 (env[ENV_IDX["wave_from"]] + math.pi, env[ENV_IDX["wave_hs"]]),
                 (math.atan2(ce, cn), math.hypot(cn, ce))]
        for (towards, size), (x0, y0), arrow, text in zip(items, self.weather_at, self.weather_arrows, self.weather_values):
            arrow.set_visible(bool(size > 0))
            dx, dy = length * math.sin(towards), length * math.cos(towards)
            arrow.set_positions((x0 - dx, y0 - dy), (x0 + dx, y0 + dy))
            value = f"{size:.1f}" if size >= 1 else f"{size:.2f}"
            text.set_text(f"{value} from {compass_deg(-dx, -dy):03d}°" if size > 0 else value)

    def _panel(self, s: np.ndarray, torque: float) -> None:
        m = self.core.model
        values = (math.degrees(s[IDX["delta"]]), units.rps_to_rpm(s[IDX["n"]]), torque)
        for label, value, bar, title in zip(self.BARS, values, self.bars, self.bar_titles):
            bar.set_width(value)  # every bar starts at 0
            over = label.startswith("torque") and value > 1.0
            bar.set_color(OVER_COLOUR if over else BAR_COLOUR)
            title.set_text(f"{value:.2f}" if over or label.startswith("torque") else f"{value:.1f}")
        thrust, az = s[IDX["thrust"]], s[IDX["azimuth"]]
        scale = THRUST_ARROW_SCALE * thrust / m.max_thrust if m.max_thrust > 0 else 0.0
        x0 = (m.thruster.x / m.lpp) if m.thruster is not None else 0.0
        self.thrust_arrow.set_visible(scale > 1e-3)
        self.thrust_arrow.set_positions((0.0, x0), (scale * math.sin(az), x0 + scale * math.cos(az)))
        self.thrust_title.set_text(f"{thrust / 1e3:.0f} kN at {math.degrees(az):.0f} deg")

    # ------------------------------------------------------------------ human mode
    def _show(self, frame: np.ndarray) -> None:
        import matplotlib
        import matplotlib.pyplot as plt

        if matplotlib.get_backend().lower() in _NON_INTERACTIVE or not _display_available():
            if not self._warned:  # a plain warning: gymnasium's logger.warn would wrap it in terminal colour codes
                warnings.warn("render_mode='human' needs a display and an interactive matplotlib backend; this session "
                              f"has backend {matplotlib.get_backend()!r} and no display, so frames are drawn but not "
                              "shown. Use render_mode='rgb_array' to get them as arrays.", UserWarning, stacklevel=5)
                self._warned = True
            return
        if self._window is None:
            plt.ion()
            fig = plt.figure("trawlgym")
            self._window = (fig, fig.add_axes((0, 0, 1, 1)).imshow(frame))
            fig.axes[0].axis("off")
        else:
            self._window[1].set_data(frame)
        self._window[0].canvas.draw_idle()
        plt.pause(0.001)

    def close(self) -> None:
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None
