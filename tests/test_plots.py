"""Tests for ship.plots (trajectory / time-history plotting)."""

from __future__ import annotations

import math
import pathlib

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from ship.studies import plots  # noqa: E402
from ship.studies.overshoot import zigzag_overshoots  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
L = 60.0  # m, Lpp
B = 13.0  # m, beam
R = 240.0  # m, turning radius (4 L)
U = 5.0  # m/s
BETA_DEG = 6.0  # drift angle in the turn


def turn_history(n: int = 400, starboard: bool = True, with_optional: bool = True):
    """Steady turn on a circle of radius R, starting at the origin heading north."""
    sign = 1.0 if starboard else -1.0
    r = sign * U / R  # rad/s
    t = np.linspace(0.0, 1.2 * 2 * math.pi / abs(r), n)  # a bit more than one circle
    psi = r * t
    beta = math.radians(BETA_DEG) * sign
    h = {
        "t": t,
        "x": R * np.sin(abs(psi)),
        "y": sign * R * (1.0 - np.cos(psi)),
        "psi": psi,
        "u": np.full(n, U * math.cos(beta)),
        "v": np.full(n, -U * math.sin(beta)),  # bow inside the circle: v to port
        "r": np.full(n, r),
        "delta": np.full(n, sign * math.radians(35.0)),
        "rpm": np.full(n, 180.0),
    }
    if with_optional:
        lag = 0.25 * sign  # gear trails behind, on a smaller circle
        rg = R - 30.0
        h["torque_ratio"] = 1.0 + 0.2 * (1.0 - np.exp(-t / 30.0))
        h["thrust_T"] = np.full(n, 50e3)
        h["gear_x"] = rg * np.sin(abs(psi) - abs(lag))
        h["gear_y"] = sign * (R - rg * np.cos(psi - lag))
    return h


def zigzag_history(angle_deg: float = 10.0, dt: float = 0.5, t_end: float = 400.0):
    """First-order Nomoto ship doing a zig-zag manoeuvre (rudder rate limited)."""
    K, T = 0.06, 20.0  # 1/s, s
    rate = math.radians(2.5)  # rad/s rudder rate
    a = math.radians(angle_deg)
    n = int(t_end / dt) + 1
    t = np.arange(n) * dt
    psi = np.zeros(n)
    r = np.zeros(n)
    delta = np.zeros(n)
    target = a
    for i in range(1, n):
        if psi[i - 1] >= a and target > 0:
            target = -a
        elif psi[i - 1] <= -a and target < 0:
            target = a
        delta[i] = delta[i - 1] + np.clip(target - delta[i - 1], -rate * dt, rate * dt)
        r[i] = r[i - 1] + dt * (K * delta[i] - r[i - 1]) / T
        psi[i] = psi[i - 1] + dt * r[i]
    return {"t": t, "psi": psi, "delta": delta, "r": r}


def polygon_centroid(p: np.ndarray) -> np.ndarray:
    x, y = p[:, 0], p[:, 1]
    xs, ys = np.roll(x, -1), np.roll(y, -1)
    cross = x * ys - xs * y
    area = 0.5 * cross.sum()
    return np.array([((x + xs) * cross).sum(), ((y + ys) * cross).sum()]) / (6 * area)


def assert_png(path: pathlib.Path) -> None:
    assert path.is_file()
    data = path.read_bytes()
    assert len(data) > 1000
    assert data[:8] == PNG_MAGIC


@pytest.fixture(autouse=True)
def _no_leaked_figures():
    plt.close("all")
    yield
    assert plt.get_fignums() == [], "a figure was left open"


# --------------------------------------------------------------------------- #
# ship_outline
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("psi_deg", [0.0, 37.0, 90.0, 180.0, 251.0, -30.0])
def test_outline_geometry(psi_deg):
    x, y = 120.0, -45.0  # north, east
    psi = math.radians(psi_deg)
    p = plots.ship_outline(x, y, psi, L, B)
    assert p.ndim == 2 and p.shape[1] == 2 and p.shape[0] >= 5

    # centroid close to (east, north) = (y, x)
    c = polygon_centroid(p)
    assert np.hypot(c[0] - y, c[1] - x) < 0.06 * L

    # extents along and across the heading
    fwd = np.array([math.sin(psi), math.cos(psi)])  # (east, north)
    stb = np.array([math.cos(psi), -math.sin(psi)])
    rel = p - np.array([y, x])
    along, across = rel @ fwd, rel @ stb
    assert along.max() - along.min() == pytest.approx(L, rel=0.02)
    assert across.max() - across.min() == pytest.approx(B, rel=0.02)
    # midships reference: stern and bow tip at -L/2, +L/2
    assert along.max() == pytest.approx(L / 2, rel=0.02)
    assert along.min() == pytest.approx(-L / 2, rel=0.02)

    # the bow is pointed: near the tip the hull is much narrower than the beam
    near_tip = along > 0.45 * L
    assert np.all(np.abs(across[near_tip]) < 0.3 * B)
    # the aft body is full width
    aft = along < 0.0
    assert np.abs(across[aft]).max() == pytest.approx(B / 2, rel=0.02)


def test_outline_bow_direction():
    # psi = 90 deg: bow to the east
    p = plots.ship_outline(0.0, 0.0, math.pi / 2, L, B)
    bow = p[np.argmax(p[:, 0])]
    assert bow[0] == pytest.approx(L / 2, rel=1e-6)
    assert bow[1] == pytest.approx(0.0, abs=1e-6)
    assert np.allclose(p[0], bow)  # row 0 is the bow tip
    # psi = 0: bow north; psi = 180 deg: bow south
    assert plots.ship_outline(0.0, 0.0, 0.0, L, B)[0] == pytest.approx([0.0, L / 2])
    assert plots.ship_outline(0.0, 0.0, math.pi, L, B)[0] == pytest.approx(
        [0.0, -L / 2], abs=1e-9
    )


def test_outline_rejects_bad_size():
    with pytest.raises(ValueError):
        plots.ship_outline(0.0, 0.0, 0.0, 0.0, B)


# --------------------------------------------------------------------------- #
# axes-level functions
# --------------------------------------------------------------------------- #
def test_plot_trajectory_coordinates():
    h = turn_history()
    h["x"] = h["x"] + 1000.0  # start point away from origin: plot is relative
    h["y"] = h["y"] - 500.0
    h["gear_x"] = h["gear_x"] + 1000.0
    h["gear_y"] = h["gear_y"] - 500.0
    fig, ax = plt.subplots()
    try:
        plots.plot_trajectory(ax, h, L, B, n_outlines=5)
        ship_line, gear_line = ax.lines[0], ax.lines[1]
        e, nth = ship_line.get_xdata(), ship_line.get_ydata()
        assert e[0] == pytest.approx(0.0) and nth[0] == pytest.approx(0.0)
        # starboard turn from heading north: curves to the right (east > 0)
        assert e.min() >= -1e-9 and e.max() == pytest.approx(2 * R / L, rel=1e-3)
        assert nth.max() == pytest.approx(R / L, rel=1e-3)
        assert gear_line.get_linestyle() == "--"
        assert len(ax.patches) == 5
        assert ax.get_aspect() == 1.0
        assert "y/L" in ax.get_xlabel() and "x/L" in ax.get_ylabel()
    finally:
        plt.close(fig)


def test_plot_time_histories_values():
    h = turn_history()
    panels = plots.time_history_panels(h)
    assert panels[:5] == ["speed", "drift", "yaw_rate", "rudder", "rpm"]
    assert "torque_ratio" in panels
    fig, axes = plt.subplots(len(panels) + 1, 1)  # one spare axes gets hidden
    try:
        used = plots.plot_time_histories(axes, h)
        assert len(used) == len(panels)
        speed = used[0].lines[0].get_ydata()
        assert speed == pytest.approx(U / 0.514444)
        assert used[1].lines[0].get_ydata() == pytest.approx(BETA_DEG)
        assert used[2].lines[0].get_ydata() == pytest.approx(math.degrees(U / R))
        assert used[3].lines[0].get_ydata() == pytest.approx(35.0)
        assert used[-1].get_xlabel() == "t (s)"
        assert not axes[-1].get_visible()
    finally:
        plt.close(fig)

    fig, axes = plt.subplots(3, 1)
    try:
        with pytest.raises(ValueError):
            plots.plot_time_histories(axes, h)
    finally:
        plt.close(fig)


# --------------------------------------------------------------------------- #
# figure-level functions
# --------------------------------------------------------------------------- #
def test_plot_manoeuvre_writes_png(tmp_path):
    out = plots.plot_manoeuvre(
        turn_history(), L, B, tmp_path / "sub" / "dir" / "turn.png", "35° starboard turn"
    )
    assert isinstance(out, pathlib.Path)
    assert out == tmp_path / "sub" / "dir" / "turn.png"
    assert_png(out)


def test_plot_manoeuvre_without_optional_keys(tmp_path):
    out = plots.plot_manoeuvre(
        turn_history(with_optional=False), L, B, str(tmp_path / "plain.png"), "plain"
    )
    assert_png(out)


def test_plot_turning_comparison_writes_png(tmp_path):
    hs = {
        "starboard": turn_history(starboard=True),
        "port": turn_history(starboard=False, with_optional=False),
    }
    out = plots.plot_turning_comparison(hs, L, B, tmp_path / "cmp" / "cmp.png", "port vs stb")
    assert isinstance(out, pathlib.Path)
    assert_png(out)


def test_zigzag_overshoots_and_png(tmp_path):
    h = zigzag_history(10.0)
    os_ = [angle for angle, _ in zigzag_overshoots(h, 10.0, 1.0)]
    assert len(os_) >= 3
    assert all(o > 0 for o in os_)
    # linear model: the overshoot settles to a periodic value (first is smaller)
    assert os_[0] < os_[-1]
    assert os_[-1] == pytest.approx(os_[-2], abs=0.2)
    # a record cut before the heading has turned back gives no last overshoot
    n_cut = int(np.argmax(np.abs(h["delta"]) > 0)) + 1
    idx = np.flatnonzero(np.diff(np.sign(h["delta"][n_cut:])) != 0)[0] + n_cut + 4
    cut = {k: v[:idx] for k, v in h.items()}
    assert zigzag_overshoots(cut, 10.0, 1.0) == []
    out = plots.plot_zigzag(h, 10.0, tmp_path / "zz" / "zigzag.png", "10/10 zig-zag")
    assert isinstance(out, pathlib.Path)
    assert_png(out)


# --------------------------------------------------------------------------- #
# errors
# --------------------------------------------------------------------------- #
def test_missing_keys_raise_keyerror(tmp_path):
    h = turn_history()
    del h["u"], h["rpm"]
    with pytest.raises(KeyError) as exc:
        plots.plot_manoeuvre(h, L, B, tmp_path / "x.png", "t")
    msg = str(exc.value)
    assert "'u'" in msg and "'rpm'" in msg
    assert not (tmp_path / "x.png").exists()

    h = turn_history()
    del h["psi"]
    with pytest.raises(KeyError, match="psi"):
        plots.plot_turning_comparison({"a": h}, L, B, tmp_path / "c.png", "t")
    z = zigzag_history()
    del z["delta"]
    with pytest.raises(KeyError, match="delta"):
        plots.plot_zigzag(z, 10.0, tmp_path / "z.png", "t")
    with pytest.raises(KeyError, match="x"):
        plots.validate_history({"t": np.zeros(3)})


def test_length_mismatch_raises_valueerror(tmp_path):
    h = turn_history()
    h["r"] = h["r"][:-5]
    with pytest.raises(ValueError, match="'r'"):
        plots.plot_manoeuvre(h, L, B, tmp_path / "x.png", "t")

    h = turn_history()
    h["torque_ratio"] = h["torque_ratio"][:10]  # optional keys are checked too
    with pytest.raises(ValueError, match="torque_ratio"):
        plots.plot_manoeuvre(h, L, B, tmp_path / "x.png", "t")

    z = zigzag_history()
    z["psi"] = z["psi"][1:]
    with pytest.raises(ValueError, match="psi"):
        plots.plot_zigzag(z, 10.0, tmp_path / "z.png", "t")

    h = turn_history()
    h["gear_y"] = h["gear_y"][:3]
    with pytest.raises(ValueError, match="gear_y"):
        plots.plot_turning_comparison({"a": h}, L, B, tmp_path / "c.png", "t")
    assert not any(tmp_path.iterdir())
