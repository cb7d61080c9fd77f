"""Top-down frames of one ship of a batch: track and corridor, ship outline, warp and gear, weather arrows,
and a panel of rudder, rpm, thruster force vector and shaft torque ratio.

One frame shows the state after one control interval (call ``render()`` after every step: a video of an
episode has one frame per interval, played at ``metadata["render_fps"]`` = 10 frames per second, ten
times real time with the trawler's 1 s interval).

Speed: the figure and its artists are made once. The map shows the whole track with its corridor and a
warp's length around it (a fixed view, so the axes, ticks, track and corridor are drawn once into a
background); each frame restores that background and draws only the moving artists on it (blitting on
Matplotlib's Agg canvas), a fraction of a full redraw's cost (the one measured figure: ``python -m envs.bench
--json``, ``render_ms_cpu_median``, in the README's Throughput section with its load). Every ship of a batch shares
the track, so one renderer draws any of them.

Frames are drawn into an RGB array (no display, no pyplot state), which is ``render_mode="rgb_array"``.
``"human"`` shows the same frames in a pyplot window when the session has an interactive backend and a
display; without one (a headless machine, where matplotlib falls back to Agg) it warns once and only
draws, so a run does not fail for want of a screen.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, Polygon, Rectangle

from ship import units
from ship.model import ENV_IDX, IDX
from ship.trawl import ConstantPullTrawl

from .kernel import OUT_IDX

_NON_INTERACTIVE = ("agg", "pdf", "ps", "svg", "pgf", "cairo", "template")


def ship_outline(lpp: float, beam: float) -> np.ndarray:
    """Waterline outline in body axes ((x forward, y starboard), m): pointed bow, full stern."""
    half = 0.5 * beam
    x = np.array([0.5, 0.36, 0.15, -0.42, -0.5, -0.5, -0.42, 0.15, 0.36]) * lpp
    y = np.array([0.0, 0.75, 1.0, 1.0, 0.85, -0.85, -1.0, -1.0, -0.75]) * half
    return np.column_stack([x, y])


def _to_earth(points: np.ndarray, north: float, east: float, psi: float) -> np.ndarray:
    """Body-axis points (x, y) to plot coordinates (east, north), m."""
    c, s = math.cos(psi), math.sin(psi)
    n = north + points[:, 0] * c - points[:, 1] * s
    e = east + points[:, 0] * s + points[:, 1] * c
    return np.column_stack([e, n])


def _display_available() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def map_extent(points: np.ndarray, margin: float) -> tuple[float, float, float, float]:
    """(east min, east max, north min, north max) of the waypoints (north, east) with ``margin`` m around them."""
    return (points[:, 1].min() - margin, points[:, 1].max() + margin, points[:, 0].min() - margin, points[:, 0].max() + margin)


# The look of a frame: figure fractions (left, bottom, width, height), colours, line widths and font sizes. What
# a frame shows (positions, directions, lengths, values) is computed in the methods below.
MAP_AXES = (0.07, 0.08, 0.56, 0.84)
BAR_AXES = (0.70, 0.82, 0.27, 0.05)  # the first bar; the next ones BAR_STEP lower
BAR_STEP = 0.14
THRUSTER_AXES = (0.72, 0.08, 0.22, 0.36)
TITLE_AT = (0.07, 0.95)
FONT = {"title": 9, "label": 8, "tick": 7, "weather": 7}
TRACK = {"color": "tab:blue", "lw": 1.2, "ls": "-"}
CORRIDOR = {"color": "tab:blue", "lw": 0.8, "ls": ":"}
HULL = {"fc": "tab:orange", "ec": "k", "lw": 0.8, "zorder": 5}
PANEL_HULL = {"fc": "0.85", "ec": "k", "lw": 0.6}
WARP = {"color": "0.3", "lw": 0.8, "ls": "-"}
GEAR = {"color": "0.2", "ms": 6, "marker": "s", "ls": "none"}
ARROW = {"arrowstyle": "-|>", "mutation_scale": 10, "shrinkA": 0.0, "shrinkB": 0.0}
WEATHER = (("tab:green", "wind (m/s)"), ("tab:cyan", "waves Hs (m)"), ("tab:purple", "current (m/s)"))
WEATHER_AT = {"x": 0.1, "top": 0.1, "row": 0.15, "text_dx": 0.08, "text_dy": 0.03}  # of the view's half-width
BAR_COLOUR, OVER_COLOUR, THRUST_COLOUR, PULL_COLOUR = "tab:blue", "tab:red", "tab:red", "0.3"
VIEW_MARGIN_WARPS = 1.1  # the map shows the track, its corridor and this many warp lengths around them
ARROW_HALF_LENGTH = 0.05  # weather arrows: half-length, of the view's half-width
THRUST_ARROW_SCALE = 0.45  # the thruster arrow at T_max, in ship lengths (the panel's hull is 1 long)
PULL_ARROW_WARPS = 0.4  # the paper's pull arrow, in warp lengths
TORQUE_AXIS_MAX = 1.3  # Q / Q_rated at the end of the torque bar


def _arrow(colour: str, lw: float = 1.5) -> FancyArrowPatch:
    return FancyArrowPatch((0.0, 0.0), (0.0, 0.0), color=colour, lw=lw, animated=True, **ARROW)


class Renderer:
    """Draws ship ``i`` of a TrackKeepingCore; ``draw(i)`` returns an (H, W, 3) uint8 array."""

    BARS = ("rudder (deg)", "rpm", "torque Q/Q_rated")

    def __init__(self, core, human: bool = False, size_px: tuple[int, int] = (800, 500)) -> None:
        self.core = core
        m = core.model
        self.fig = Figure(figsize=(size_px[0] / 100, size_px[1] / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.fig)
        self.outline = ship_outline(m.lpp, m.beam)
        self.human = human
        self._window = None
        self._warned = False
        self._background = None
        self._moving: list = []
        self._build_map()
        self._build_panel()

    # ------------------------------------------------------------------ the figure, made once
    def _animated(self, artist):
        artist.set_animated(True)
        self._moving.append(artist)
        return artist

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
        self.hull = self._animated(Polygon(self.outline, closed=True, **HULL))
        ax.add_patch(self.hull)
        (self.warp,) = ax.plot([], [], **WARP)
        (self.gear,) = ax.plot([], [], **GEAR)
        self._animated(self.warp)
        self._animated(self.gear)
        self.pull = self._animated(_arrow(PULL_COLOUR, 1.0))
        ax.add_patch(self.pull)
        self.title = self._animated(self.fig.text(*TITLE_AT, "", fontsize=FONT["title"]))
        # static labels go into the background; only the numbers are drawn per frame (text costs ~45 us a glyph)
        left, top, half = self.view
        self.weather_arrows, self.weather_values, self.weather_at = [], [], []
        for row, (colour, label) in enumerate(WEATHER):
            x0, y0 = left + WEATHER_AT["x"] * half, top - (WEATHER_AT["top"] + WEATHER_AT["row"] * row) * half
            self.weather_at.append((x0, y0))
            tx, ty = x0 + WEATHER_AT["text_dx"] * half, WEATHER_AT["text_dy"] * half
            ax.text(tx, y0 + ty, label, fontsize=FONT["weather"], color=colour, va="center")
            arrow = self._animated(_arrow(colour))
            ax.add_patch(arrow)
            self.weather_arrows.append(arrow)
            self.weather_values.append(self._animated(ax.text(tx, y0 - ty, "", fontsize=FONT["weather"], color=colour,
                                                              va="center")))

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
            self.bar_titles.append(self._animated(ax.text(1.0, 1.15, "", fontsize=FONT["label"], ha="right",
                                                          transform=ax.transAxes)))
        ax = self.fig.add_axes(THRUSTER_AXES)
        ax.add_patch(Polygon(self.outline[:, ::-1] / m.lpp, closed=True, **PANEL_HULL))  # (starboard, ahead) axes
        ax.set_xlim(-0.6, 0.6)
        ax.set_ylim(-0.6, 0.6)
        ax.set_aspect("equal")
        ax.axis("off")
        self.thrust_arrow = self._animated(_arrow(THRUST_COLOUR))
        ax.add_patch(self.thrust_arrow)
        ax.text(0.0, 1.02, "thruster", fontsize=FONT["label"], transform=ax.transAxes)
        self.thrust_title = self._animated(ax.text(1.0, 1.02, "", fontsize=FONT["label"], ha="right",
                                                   transform=ax.transAxes))

    # ------------------------------------------------------------------ one frame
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

    def _update(self, i: int) -> None:
        core, m = self.core, self.core.model
        s, env = core.state[i], core.weather.env[i]
        north, east, psi = s[IDX["x"]], s[IDX["y"]], s[IDX["psi"]]
        self.hull.set_xy(_to_earth(self.outline, north, east, psi))
        self._trawl(s)
        bf = core.weather.beaufort[core.weather.scenario[i]]
        self.title.set_text(f"ship {i}  t {core.steps[i] * core.dt:.0f} s  BF {bf if bf >= 0 else '-'}  "
                            f"{units.ms_to_knots(core.signal('u_water', i)):.2f} kn water  e {core.out[i, OUT_IDX['cross_track']]:.0f} m")
        self._weather(env)
        self._panel(s, core.signal("shaft_torque_ratio", i))

    def _trawl(self, s: np.ndarray) -> None:
        m = self.core.model
        shown = m.trawl is not None
        constant = shown and isinstance(m.trawl, ConstantPullTrawl)
        self.warp.set_visible(shown and not constant)
        self.gear.set_visible(shown and not constant)
        self.pull.set_visible(constant)
        if not shown:
            return
        north, east, psi = s[IDX["x"]], s[IDX["y"]], s[IDX["psi"]]
        tow_n, tow_e = north + m.trawl.x_tow * math.cos(psi), east + m.trawl.x_tow * math.sin(psi)
        if constant:  # the paper's pull along -x: no gear position to draw
            length = PULL_ARROW_WARPS * m.trawl.warp_length
            self.pull.set_positions((tow_e, tow_n), (tow_e - length * math.sin(psi), tow_n - length * math.cos(psi)))
            return
        gn, ge = s[IDX["gear_x"]], s[IDX["gear_y"]]
        self.warp.set_data([tow_e, ge], [tow_n, gn])
        self.gear.set_data([ge], [gn])

    def _weather(self, env: np.ndarray) -> None:
        """Arrows pointing where wind, waves and current go, in the map's top-left corner."""
        length = ARROW_HALF_LENGTH * self.view[2]
        cn, ce = env[ENV_IDX["current_north"]], env[ENV_IDX["current_east"]]
        items = [(env[ENV_IDX["wind_from"]] + math.pi, env[ENV_IDX["wind_speed"]]),
                 (env[ENV_IDX["wave_from"]] + math.pi, env[ENV_IDX["wave_hs"]]),
                 (math.atan2(ce, cn), math.hypot(cn, ce))]
        for (towards, size), (x0, y0), arrow, text in zip(items, self.weather_at, self.weather_arrows, self.weather_values):
            arrow.set_visible(bool(size > 0))
            dx, dy = length * math.sin(towards), length * math.cos(towards)
            arrow.set_positions((x0 - dx, y0 - dy), (x0 + dx, y0 + dy))
            text.set_text(f"{size:.1f}" if size >= 1 else f"{size:.2f}")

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
            if not self._warned:
                from gymnasium import logger

                logger.warn("render_mode='human' needs a display and an interactive matplotlib backend; this session "
                            f"has backend {matplotlib.get_backend()!r} and no display, so frames are drawn but not shown. "
                            "Use render_mode='rgb_array' to get them as arrays.")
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
