"""Plots of simulated ship manoeuvres (trajectories and time histories).

All functions take a ``history`` mapping of equally long 1-D arrays in SI
units:

=============  =====  =========================================================
key            unit   meaning
=============  =====  =========================================================
``t``          s      time
``x``          m      position north (earth-fixed)
``y``          m      position east (earth-fixed)
``psi``        rad    heading, clockwise from north
``u``          m/s    surge velocity (body-fixed, forward)
``v``          m/s    sway velocity (body-fixed, positive to starboard)
``r``          rad/s  yaw rate (positive clockwise seen from above)
``delta``      rad    rudder (or azimuth thruster) angle
``rpm``        1/min  propeller shaft speed
=============  =====  =========================================================

Optional keys: ``torque_ratio`` (-, shaft torque / approach torque),
``thrust_T`` (N, azimuth thruster thrust), ``gear_x`` / ``gear_y`` (m, trawl
gear position north / east).  Other keys are ignored.

Plots put east on the horizontal axis and north on the vertical axis, so a
starboard turn started on a northerly heading curves to the right.

Matplotlib is used with the non-interactive Agg backend; figures are written
to PNG files and closed, nothing is ever shown on screen.
"""

from __future__ import annotations

import pathlib
from collections.abc import Mapping, Sequence
from os import PathLike

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from .overshoot import zigzag_overshoots  # noqa: E402

__all__ = [
    "KNOT_M_S",
    "REQUIRED_KEYS",
    "OPTIONAL_KEYS",
    "validate_history",
    "ship_outline",
    "time_history_panels",
    "plot_trajectory",
    "plot_time_histories",
    "plot_manoeuvre",
    "plot_turning_comparison",
    "plot_zigzag",
]

#: One international knot in m/s.
KNOT_M_S = 0.514444

#: Keys every full manoeuvre history must contain.
REQUIRED_KEYS: tuple[str, ...] = ("t", "x", "y", "psi", "u", "v", "r", "delta", "rpm")

#: Keys that are used when present.
OPTIONAL_KEYS: tuple[str, ...] = ("torque_ratio", "thrust_T", "gear_x", "gear_y")

_TRAJECTORY_KEYS: tuple[str, ...] = ("x", "y", "psi")
_ZIGZAG_KEYS: tuple[str, ...] = ("t", "psi", "delta")

History = Mapping[str, np.ndarray]


# --------------------------------------------------------------------------- #
# input checking
# --------------------------------------------------------------------------- #
def validate_history(
    history: History,
    required: Sequence[str] = REQUIRED_KEYS,
    optional: Sequence[str] = OPTIONAL_KEYS,
) -> dict[str, np.ndarray]:
    """Check a history and return its used arrays as 1-D float arrays.

    Parameters
    ----------
    history:
        Mapping of key -> 1-D array (SI units, see module docstring).
    required:
        Keys that must be present.
    optional:
        Keys that are taken along (and length-checked) when present.

    Returns
    -------
    dict
        ``{key: np.ndarray(float)}`` for the required keys and those optional
        keys that are present.

    Raises
    ------
    KeyError
        If required keys are missing; the message names all missing keys.
    ValueError
        If an array is not 1-D, is empty, or the arrays differ in length
        (the message names the keys and their lengths).
    """
    missing = [k for k in required if k not in history]
    if missing:
        raise KeyError(
            "history is missing required key(s): " + ", ".join(repr(k) for k in missing)
        )
    keys = list(required) + [k for k in optional if k in history and k not in required]
    arrays: dict[str, np.ndarray] = {}
    for k in keys:
        a = np.asarray(history[k], dtype=float)
        if a.ndim != 1:
            raise ValueError(f"history[{k!r}] must be 1-D, got shape {a.shape}")
        arrays[k] = a
    lengths = {k: a.size for k, a in arrays.items()}
    if len(set(lengths.values())) > 1:
        desc = ", ".join(f"{k!r}: {n}" for k, n in lengths.items())
        raise ValueError(f"history arrays differ in length ({desc})")
    if arrays and next(iter(lengths.values())) == 0:
        raise ValueError("history arrays are empty")
    if ("gear_x" in arrays) != ("gear_y" in arrays):
        present = "gear_x" if "gear_x" in arrays else "gear_y"
        other = "gear_y" if present == "gear_x" else "gear_x"
        raise KeyError(f"history has {present!r} but is missing {other!r}")
    return arrays


# --------------------------------------------------------------------------- #
# geometry
# --------------------------------------------------------------------------- #
def _outline_body(length_m: float, beam_m: float) -> np.ndarray:
    """Ship planform in body axes: columns (forward, starboard), in m.

    The reference point (origin) is midships, half way between stern and
    bow tip.  The bow is pointed over the forward 20 % of the length
    (parabolic waterline), the aft body is rectangular with slightly
    rounded stern corners.  Points run clockwise seen from above
    (bow tip -> starboard side -> stern -> port side).
    """
    half_l = 0.5 * length_m
    half_b = 0.5 * beam_m
    x_shoulder = half_l - 0.2 * length_m  # start of the bow taper
    r_stern = min(0.15 * beam_m, 0.05 * length_m)  # stern corner radius

    # starboard bow: from tip to shoulder, half-breadth b(1 - xi^2)
    xi = np.linspace(1.0, 0.0, 9)  # 1 at the tip, 0 at the shoulder
    bow_fwd = x_shoulder + xi * (half_l - x_shoulder)
    bow_stb = half_b * (1.0 - xi**2)

    # starboard stern corner: quarter circle centred at (-L/2 + r, B/2 - r)
    ang = np.linspace(0.0, 0.5 * np.pi, 5)
    corner_fwd = -half_l + r_stern - r_stern * np.sin(ang)
    corner_stb = half_b - r_stern + r_stern * np.cos(ang)

    fwd_stb = np.concatenate([bow_fwd, corner_fwd])
    stb_stb = np.concatenate([bow_stb, corner_stb])
    # port side is the mirror image, traversed back towards the bow
    fwd = np.concatenate([fwd_stb, fwd_stb[::-1][1:-1]])
    stb = np.concatenate([stb_stb, -stb_stb[::-1][1:-1]])
    return np.column_stack([fwd, stb])


def ship_outline(
    x: float, y: float, psi: float, length_m: float, beam_m: float
) -> np.ndarray:
    """Polygon of a simple ship planform in (east, north) plot coordinates.

    Parameters
    ----------
    x:
        Position north of the ship reference point (midships), m.
    y:
        Position east of the ship reference point (midships), m.
    psi:
        Heading, rad, clockwise from north (0 = bow north, pi/2 = bow east).
    length_m:
        Ship length (Lpp), m; the outline spans this length along the heading,
        from stern at -L/2 to bow tip at +L/2 about (x, y).
    beam_m:
        Ship beam, m; the outline spans this width across the heading.

    Returns
    -------
    np.ndarray
        Shape (k, 2), columns (east, north) in m.  Row 0 is the bow tip.
        The polygon is open (first point not repeated).
    """
    if not (length_m > 0 and beam_m > 0):
        raise ValueError(f"length_m and beam_m must be positive, got {length_m}, {beam_m}")
    body = _outline_body(float(length_m), float(beam_m))
    fwd, stb = body[:, 0], body[:, 1]
    s, c = np.sin(psi), np.cos(psi)
    # forward unit vector (east, north) = (sin psi, cos psi)
    # starboard unit vector (east, north) = (cos psi, -sin psi)
    east = float(y) + fwd * s + stb * c
    north = float(x) + fwd * c - stb * s
    return np.column_stack([east, north])


# --------------------------------------------------------------------------- #
# axes-level plots
# --------------------------------------------------------------------------- #
def plot_trajectory(
    ax: Axes,
    history: History,
    length_m: float,
    beam_m: float,
    n_outlines: int = 8,
    *,
    color: str | None = None,
    label: str | None = None,
    origin: tuple[float, float] | None = None,
) -> Axes:
    """Plot the track of the ship (and trawl gear) on ``ax``.

    Horizontal axis: east, vertical axis: north, both in ship lengths
    (y/L, x/L) relative to the start point; equal aspect ratio.

    Parameters
    ----------
    ax:
        Matplotlib axes to draw on.
    history:
        Needs ``x``, ``y`` (m) and ``psi`` (rad); uses ``gear_x``/``gear_y``
        (m) if present (drawn dashed).
    length_m, beam_m:
        Ship length (Lpp) and beam, m; length is the axis scale.
    n_outlines:
        Number of ship outlines drawn at evenly spaced samples (first and
        last included); 0 draws none.
    color:
        Line / outline colour (default: next colour of the axes cycle).
    label:
        Legend label for the ship track.
    origin:
        (x0, y0) in m to measure from; default the first sample.

    Returns
    -------
    Axes
        ``ax``.
    """
    h = validate_history(history, required=_TRAJECTORY_KEYS)
    x, y, psi = h["x"], h["y"], h["psi"]
    x0, y0 = (x[0], y[0]) if origin is None else (float(origin[0]), float(origin[1]))
    L = float(length_m)
    if not L > 0:
        raise ValueError(f"length_m must be positive, got {length_m}")

    (line,) = ax.plot((y - y0) / L, (x - x0) / L, color=color, lw=1.5, label=label)
    color = line.get_color()

    if "gear_x" in h:
        gear_label = f"{label}: trawl gear" if label else "trawl gear"
        ax.plot(
            (h["gear_y"] - y0) / L,
            (h["gear_x"] - x0) / L,
            ls="--",
            lw=1.2,
            color=color,
            alpha=0.8,
            label=gear_label,
        )

    n = x.size
    if n_outlines > 0:
        idx = np.unique(np.round(np.linspace(0, n - 1, int(n_outlines))).astype(int))
        for i in idx:
            poly = ship_outline(x[i] - x0, y[i] - y0, psi[i], L, beam_m) / L
            ax.add_patch(
                Polygon(poly, closed=True, facecolor=color, edgecolor="k",
                        alpha=0.35, lw=0.6)
            )
    ax.plot([(y[0] - y0) / L], [(x[0] - x0) / L], "o", color=color, ms=4)

    ax.set_xlabel("y/L (east)")
    ax.set_ylabel("x/L (north)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.4)
    ax.autoscale_view()
    return ax


def time_history_panels(history: History) -> list[str]:
    """Names of the panels :func:`plot_time_histories` draws for ``history``.

    Always ``speed``, ``drift``, ``yaw_rate``, ``rudder``, ``rpm``; then
    ``torque_ratio`` and ``thrust`` if ``torque_ratio`` / ``thrust_T`` are
    in the history.
    """
    panels = ["speed", "drift", "yaw_rate", "rudder", "rpm"]
    if "torque_ratio" in history:
        panels.append("torque_ratio")
    if "thrust_T" in history:
        panels.append("thrust")
    return panels


def plot_time_histories(axes: Sequence[Axes], history: History) -> list[Axes]:
    """Plot time histories, one quantity per axes, against time in s.

    Panels (in this order, see :func:`time_history_panels`):

    * speed U = sqrt(u^2 + v^2), kn (1 kn = 0.514444 m/s)
    * drift angle beta = atan2(-v, u), deg
    * yaw rate r, deg/s
    * rudder angle delta, deg
    * shaft speed, rpm
    * torque ratio Q/Q_approach, - (if ``torque_ratio`` present)
    * azimuth thrust T, kN (if ``thrust_T`` present)

    Parameters
    ----------
    axes:
        At least ``len(time_history_panels(history))`` axes; extra axes are
        hidden.
    history:
        Full manoeuvre history (see module docstring).

    Returns
    -------
    list of Axes
        The axes used.
    """
    h = validate_history(history)
    panels = time_history_panels(h)
    axes = list(np.ravel(np.asarray(axes, dtype=object)))
    if len(axes) < len(panels):
        raise ValueError(
            f"need {len(panels)} axes for panels {panels}, got {len(axes)}"
        )
    t = h["t"]
    data = {
        "speed": (np.hypot(h["u"], h["v"]) / KNOT_M_S, "U (kn)"),
        "drift": (np.degrees(np.arctan2(-h["v"], h["u"])), "β (deg)"),
        "yaw_rate": (np.degrees(h["r"]), "r (deg/s)"),
        "rudder": (np.degrees(h["delta"]), "δ (deg)"),
        "rpm": (h["rpm"], "n (rpm)"),
    }
    if "torque_ratio" in h:
        data["torque_ratio"] = (h["torque_ratio"], "Q/Q₀ (-)")
    if "thrust_T" in h:
        data["thrust"] = (h["thrust_T"] / 1000.0, "T (kN)")

    used = axes[: len(panels)]
    for ax, name in zip(used, panels):
        values, ylabel = data[name]
        ax.plot(t, values, lw=1.3)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.4)
        if t[-1] > t[0]:
            ax.set_xlim(t[0], t[-1])
        ax.margins(y=0.1)
    for ax in used[:-1]:
        ax.tick_params(labelbottom=False)
    used[-1].set_xlabel("t (s)")
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    return used


# --------------------------------------------------------------------------- #
# figure-level plots
# --------------------------------------------------------------------------- #
def _save(fig: plt.Figure, path: str | PathLike) -> pathlib.Path:
    """Save ``fig`` as PNG at ``path`` (creating folders), close it."""
    out = pathlib.Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        fig.savefig(out, dpi=110, format="png")
    finally:
        plt.close(fig)
    return out


def plot_manoeuvre(
    history: History,
    length_m: float,
    beam_m: float,
    path: str | PathLike,
    title: str = "",
    n_outlines: int = 8,
) -> pathlib.Path:
    """Trajectory (left, large) and stacked time histories (right) in one PNG.

    Parameters
    ----------
    history:
        Full manoeuvre history (see module docstring), SI units.
    length_m, beam_m:
        Ship length (Lpp) and beam, m.
    path:
        Output PNG file; parent folders are created.
    title:
        Figure title.
    n_outlines:
        Number of ship outlines on the trajectory.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    h = validate_history(history)
    panels = time_history_panels(h)
    n = len(panels)
    fig = plt.figure(figsize=(14, max(7.0, 1.35 * n + 1.0)))
    gs = fig.add_gridspec(n, 2, width_ratios=[1.25, 1.0], wspace=0.22, hspace=0.12)
    ax_traj = fig.add_subplot(gs[:, 0])
    first = fig.add_subplot(gs[0, 1])
    axes = [first] + [fig.add_subplot(gs[i, 1], sharex=first) for i in range(1, n)]
    plot_trajectory(ax_traj, h, length_m, beam_m, n_outlines=n_outlines, label="ship")
    if "gear_x" in h:
        ax_traj.legend(loc="best", fontsize=9)
    plot_time_histories(axes, h)
    if title:
        fig.suptitle(title)
    fig.subplots_adjust(left=0.06, right=0.97, bottom=0.07, top=0.93 if title else 0.97)
    return _save(fig, path)


def plot_turning_comparison(
    histories: Mapping[str, History],
    length_m: float,
    beam_m: float,
    path: str | PathLike,
    title: str = "",
    n_outlines: int = 6,
) -> pathlib.Path:
    """Several trajectories on one axes with a legend, saved as PNG.

    Each trajectory is drawn relative to its own start point, in ship
    lengths (east horizontal, north vertical), e.g. port vs starboard turn.

    Parameters
    ----------
    histories:
        ``{legend label: history}``; each history needs ``x``, ``y`` (m)
        and ``psi`` (rad), ``gear_x``/``gear_y`` are drawn if present.
    length_m, beam_m:
        Ship length (Lpp) and beam, m.
    path:
        Output PNG file; parent folders are created.
    title:
        Axes title.
    n_outlines:
        Ship outlines per trajectory.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    if not histories:
        raise ValueError("histories is empty")
    # check all first so that no figure is left open on error
    checked = {}
    for name, hist in histories.items():
        try:
            checked[name] = validate_history(hist, required=_TRAJECTORY_KEYS)
        except KeyError as exc:
            raise KeyError(f"history {name!r}: {exc.args[0]}") from None
        except ValueError as exc:
            raise ValueError(f"history {name!r}: {exc}") from None
    fig, ax = plt.subplots(figsize=(9, 8))
    for name, h in checked.items():
        plot_trajectory(ax, h, length_m, beam_m, n_outlines=n_outlines, label=str(name))
    ax.legend(loc="best", fontsize=9)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_zigzag(
    history: History,
    angle_deg: float,
    path: str | PathLike,
    title: str = "",
) -> pathlib.Path:
    """Classic zig-zag plot: heading change and rudder angle vs time.

    Heading change psi - psi(0) (deg, unwrapped) and rudder angle (deg) are
    drawn on one axes against time (s), with horizontal lines at
    +/- ``angle_deg``.  Overshoot angles (ship.studies.overshoot.zigzag_overshoots)
    are listed in the legend box.

    Parameters
    ----------
    history:
        Needs ``t`` (s), ``psi`` (rad), ``delta`` (rad).
    angle_deg:
        Zig-zag angle, deg (e.g. 10 for a 10/10 test).
    path:
        Output PNG file; parent folders are created.
    title:
        Axes title.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    h = validate_history(history, required=_ZIGZAG_KEYS, optional=())
    t = h["t"]
    dpsi = np.degrees(np.unwrap(h["psi"]) - h["psi"][0])
    delta = np.degrees(h["delta"])
    a = abs(float(angle_deg))
    nonzero = np.flatnonzero(delta != 0.0)
    first_side = float(np.sign(delta[nonzero[0]])) if nonzero.size else 1.0
    overshoots = [angle for angle, _ in zigzag_overshoots(h, a, first_side)]

    fig, ax = plt.subplots(figsize=(11, 5.5))
    ax.plot(t, dpsi, lw=1.6, label="heading change ψ−ψ₀ (deg)")
    ax.plot(t, delta, lw=1.3, ls="-.", label="rudder δ (deg)")
    for level in (a, -a):
        ax.axhline(level, color="0.4", lw=0.9, ls=":")
    ax.axhline(0.0, color="k", lw=0.6)
    if overshoots:
        txt = ", ".join(
            f"{i + 1}. {o:.1f}°" for i, o in enumerate(overshoots[:3])
        )
        ax.plot([], [], " ", label=f"overshoot: {txt}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("angle (deg)")
    if t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize=9, framealpha=0.85)
    ax.set_title(title or f"zig-zag {a:g}/{a:g}")
    fig.tight_layout()
    return _save(fig, path)
