"""Settled fraction: how many random episodes of a Beaufort scenario start settled in their weather (ship.trim).

    python -m ship.studies.settled_fraction [--beaufort 9] [--draws 4000] [--seed 0] [--json]

Issue 17 item 5: the settled start (envs/README.md "Episodes") failed for 3.5 % of BF 9 draws, all with the weather
from astern. This command draws ``--draws`` episodes of the task in Beaufort ``B`` (the presets trackkeeping_bf6..9:
scenario configs/scenarios/bf<B>, random directions) as the environment draws them, trims each ship (ship.thruster_trim.settle_with_thruster:
3 kn through the water, the task's rpm range 76-100, Q / Q_rated <= 0.95, the thruster helping where the rudder
cannot, as the environment with its thruster does) and prints the settled fraction with its
95 % Wilson interval, the fraction the first, compiled Newton solve alone settles (the trim before the drift scan),
and the unsettled ships per direction sector of the wind relative to the course over ground (head 0-22.5 deg, bow
22.5-67.5, beam 67.5-112.5, quarter 112.5-157.5, following 157.5-180, each side; the waves come from within 30 deg of
the wind, the current from anywhere).

The draws are the environment's own, made here with ship/ only (docs/ARCHITECTURE.md: a study does not import
envs): draw j is episode j of ``TrackKeepingVectorEnv(n, config="trackkeeping_bf<B>").reset(seed=seed)``, from the
generator seeded ``seed + j`` in envs.weather's and envs.core's order (scenario, wind, wave spread, current, the gusts
(ship.gusts), cross-track offset, course offset), with the task's defaults below; tests/test_settled_fraction.py
holds these to envs.config and the draws and settled flags to the environment's reset.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time

import numpy as np

from .. import units
from ..cli import emit, fail
from ..configbase import ConfigError
from ..gusts import GustGenerator
from ..scenario import load_scenario, model_for, resolve_weather
from ..thruster_trim import settle_with_thruster
from ..trim import SETTLE_METHODS

# the task's defaults (envs/config.py; configs/envs/trackkeeping_bf<B>.yaml sets only the scenario)
WAVE_SPREAD_DEG = 30.0  # weather.wave_spread_deg
GUST_COMPONENTS = 200  # weather.gust_components
CROSS_TRACK_M = 20.0  # initial.cross_track_m
HEADING_DEG = 10.0  # initial.heading_deg: course over ground off the track's
TRACK_COURSE_DEG = 0.0  # track.course_deg
RPM_RANGE = (76.0, 100.0)  # actions.rpm_range
TORQUE_RATIO = 0.95  # initial.settled_torque_ratio
SECTORS = (("head", 0.0, 22.5), ("bow", 22.5, 67.5), ("beam", 67.5, 112.5), ("quarter", 112.5, 157.5),
           ("following", 157.5, 180.0))
Z95 = 1.959963984540054


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion k / n (two-sided, normal quantile z)."""
    if n <= 0:
        raise ValueError(f"n must be positive, got {n}")
    p = k / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def sector_of(relative_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sector index into SECTORS, starboard?) of directions ``relative_deg`` the weather comes from relative to the
    course (deg, > 0 from starboard)."""
    rel = (np.asarray(relative_deg, dtype=float) + 180.0) % 360.0 - 180.0  # [-180, 180)
    edges = np.array([s[1] for s in SECTORS[1:]])
    return np.searchsorted(edges, np.abs(rel), side="right"), rel >= 0.0


def draw_episodes(beaufort: int, draws: int, seed: int) -> dict:
    """The episodes j = 0 .. draws - 1 (module docstring): arrays of the course (rad), the directions the wind, waves and
    current come from (rad), the mean environment rows (draws, len(ENVIRONMENT)); and the model and trawling speed."""
    scenario = _scenario(beaufort)
    model = model_for(scenario)
    mean = resolve_weather(scenario, model)
    gusty = scenario.wind.enabled and scenario.wind.gusts
    gusts = GustGenerator(scenario.wind.gust_spectrum, np.zeros(1), n_components=GUST_COMPONENTS,
                          rng=np.random.default_rng(0)) if gusty else None
    spread = math.radians(WAVE_SPREAD_DEG)
    out = {key: np.empty(draws) for key in ("course", "wind_from", "wave_from", "current_from")}
    env = np.empty((draws, mean.environment(1).shape[1]))
    for j in range(draws):
        rng = np.random.default_rng(seed + j)  # gymnasium.utils.seeding.np_random(seed + j)
        rng.random()  # the scenario (one here)
        wind_from = rng.uniform(0.0, 2.0 * math.pi)
        wave_from = (wind_from + rng.uniform(-spread, spread)) % (2.0 * math.pi)
        current_from = rng.uniform(0.0, 2.0 * math.pi)
        weather = dataclasses.replace(mean, wind_from=wind_from, wave_from=wave_from, current_from=current_from)
        if gusts is not None:  # the gust draws come between the directions and the offsets
            gusts.reset(np.zeros(1, dtype=np.intp), np.array([weather.wind_speed]), rng)
        rng.uniform(-CROSS_TRACK_M, CROSS_TRACK_M)
        out["course"][j] = math.radians(TRACK_COURSE_DEG) + math.radians(rng.uniform(-HEADING_DEG, HEADING_DEG))
        out["wind_from"][j], out["wave_from"][j], out["current_from"][j] = wind_from, wave_from, current_from
        env[j] = weather.environment(1)[0]
    speed = units.knots_to_ms(model.cfg.approach.speed_kn)
    return dict(out, env=env, model=model, speed=speed, scenario=scenario.name)


def study(beaufort: int = 9, draws: int = 4000, seed: int = 0) -> dict:
    """The settled fraction of ``draws`` episodes in Beaufort ``beaufort`` from ``seed`` (module docstring)."""
    for name, value, low in (("--beaufort", beaufort, 0), ("--draws", draws, 1), ("--seed", seed, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    ep = draw_episodes(beaufort, draws, seed)
    model = ep["model"]
    rpm = tuple(units.rpm_to_rps(v) for v in RPM_RANGE)
    t0 = time.perf_counter()
    trim = settle_with_thruster(model, ep["course"], ep["speed"], ep["env"], rpm, TORQUE_RATIO)
    seconds = time.perf_counter() - t0
    newton = trim.method == SETTLE_METHODS.index("newton")
    sector, starboard = sector_of(np.degrees(ep["wind_from"] - ep["course"]))
    rows = []
    for side_name, side in (("starboard", starboard), ("port", ~starboard)):
        for k, (name, lo, hi) in enumerate(SECTORS):
            mask = side & (sector == k)
            rows.append({"sector": name, "side": side_name, "from_deg": [lo, hi], "draws": int(mask.sum()),
                         "unsettled": int((mask & ~trim.settled).sum()), "unsettled_newton": int((mask & ~newton).sum())})
    settled, first = int(trim.settled.sum()), int(newton.sum())
    return {
        "beaufort": beaufort, "scenario": ep["scenario"], "vessel": model.cfg.name, "draws": draws, "seed": seed,
        "speed_kn": units.ms_to_knots(ep["speed"]), "rpm_range": list(RPM_RANGE), "torque_ratio_limit": TORQUE_RATIO,
        "settled": settled, "settled_fraction": settled / draws, "wilson95": list(wilson_interval(settled, draws)),
        "newton_settled": first, "newton_fraction": first / draws, "newton_wilson95": list(wilson_interval(first, draws)),
        "methods": {name: int((trim.method == i).sum()) for i, name in enumerate(SETTLE_METHODS)},
        "sectors": rows,
        "drift_scan_crab_deg": _spread(np.abs(trim.drift_deg[trim.method == SETTLE_METHODS.index("drift_scan")])),
        "drift_scan_speed_kn": _spread(units.ms_to_knots(trim.speed[trim.method == SETTLE_METHODS.index("drift_scan")])),
        "trim_seconds": seconds, "trim_ms_per_draw": 1e3 * seconds / draws,
    }


def _spread(x: np.ndarray) -> dict | None:
    return None if x.size == 0 else {"min": float(x.min()), "median": float(np.median(x)), "max": float(x.max())}


def _scenario(beaufort: int):
    try:
        scenario = load_scenario(f"bf{beaufort}")
    except ConfigError:
        raise ValueError(f"--beaufort {beaufort}: no scenario 'bf{beaufort}' in configs/scenarios "
                         "(the task has BF 6-9)") from None
    if scenario.beaufort != beaufort:
        raise ValueError(f"--beaufort {beaufort}: scenario 'bf{beaufort}' is Beaufort {scenario.beaufort}")
    return scenario


def text(result: dict) -> str:
    """The result as lines of text."""
    pct = lambda x: f"{100 * x:.2f} %"  # noqa: E731
    lines = [f"BF {result['beaufort']} ({result['scenario']}, {result['vessel']}, {result['speed_kn']:.2f} kn, "
             f"{result['rpm_range'][0]:g}-{result['rpm_range'][1]:g} rpm, Q/Q_rated <= {result['torque_ratio_limit']:g}): "
             f"{result['draws']} draws from seed {result['seed']}"]
    lo, hi = result["wilson95"]
    lines.append(f"settled:               {result['settled']} of {result['draws']} = {pct(result['settled_fraction'])} "
                 f"(95 % Wilson interval {pct(lo)} - {pct(hi)})")
    lo, hi = result["newton_wilson95"]
    lines.append(f"compiled Newton alone: {result['newton_settled']} of {result['draws']} = "
                 f"{pct(result['newton_fraction'])} (95 % Wilson interval {pct(lo)} - {pct(hi)})")
    lines.append("settled by:            " + ", ".join(f"{k} {v}" for k, v in result["methods"].items() if k != "none")
                 + f"; not settled {result['methods']['none']}")
    for key, label, unit in (("drift_scan_crab_deg", "drift-scan crab", "deg"),
                             ("drift_scan_speed_kn", "drift-scan speed", "kn")):
        s = result[key]
        if s is not None:
            lines.append(f"{label + ':':23s}{s['min']:.2f} - {s['max']:.2f} {unit} (median {s['median']:.2f})")
    lines.append("unsettled per sector of the wind relative to the course over ground:")
    lines.append(f"  {'sector':10s} {'side':9s} {'from (deg)':>11s} {'draws':>6s} {'unsettled':>9s} {'newton alone':>12s}")
    for r in result["sectors"]:
        lines.append(f"  {r['sector']:10s} {r['side']:9s} {r['from_deg'][0]:>5g}-{r['from_deg'][1]:<5g} {r['draws']:>6d} "
                     f"{r['unsettled']:>9d} {r['unsettled_newton']:>12d}")
    lines.append(f"trim time: {result['trim_seconds']:.2f} s ({result['trim_ms_per_draw']:.2f} ms a draw, batched)")
    return "\n".join(lines)


def _integer(text_value: str) -> int:
    try:
        value = int(text_value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text_value!r}") from None
    return value


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ship.studies.settled_fraction", description=__doc__.split("\n\n")[0])
    p.add_argument("--beaufort", type=_integer, default=9, help="Beaufort number of the scenario bf<B> (default 9)")
    p.add_argument("--draws", type=_integer, default=4000, help="episodes to draw (default 4000)")
    p.add_argument("--seed", type=_integer, default=0, help="seed of the first episode (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    args = p.parse_args(argv)
    try:
        result = study(args.beaufort, args.draws, args.seed)
    except (ConfigError, ValueError) as exc:
        return fail(exc)
    if args.json:
        return emit(result, True)
    print(text(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
