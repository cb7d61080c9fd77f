"""VecEnv wrappers between the SB3 adapter (envs.sb3) and VecNormalize: the rpm shield, the residual policy's base
controller and the episode monitor.

    base = TrackKeepingSB3VecEnv(64, config)      # N ships in one batched env, or a mixture of several (envs.mixture)
    env = EpisodeMonitor(ResidualVecEnv(ShieldVecEnv(base, margin=0.05), spec), settle_s=60)
    env = VecNormalize(env)                        # normalises obs and reward, never the cost

On a mixture (envs.mixture.MixtureVecEnv) each part's ships are shielded with that part's own vessel and action
scaling, and the monitor's finished episodes carry each ship's config name (``env_config``).

The monitor reads the adapter's per-ship infos (cost, cross_track_m, is_success: envs.sb3.INFO_KEYS) and, given
a ``MonitorCsv``, writes every finished episode to ``monitor.csv`` in stable-baselines3's Monitor format.
"""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Optional, Sequence, Union

import numpy as np
from stable_baselines3.common.monitor import ResultsWriter
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from gymnasium import spaces

from envs.mixture import MixtureVecEnv
from envs.sb3 import TrackKeepingSB3VecEnv
from ship.configbase import ConfigError

from ..base import ControllerContext, instrument_info, reset_instruments
from ..residual import ResidualBase, ResidualSpec
from ..shield import ENV, Projection, RpmShield, shield_model
from .episodes import EpisodeStats

Base = Union[TrackKeepingSB3VecEnv, MixtureVecEnv]


def base_env(venv: VecEnv) -> Base:
    """The SB3 adapter, or the mixture of adapters, under a stack of VecEnv wrappers."""
    env = venv
    while not isinstance(env, (TrackKeepingSB3VecEnv, MixtureVecEnv)):
        if not hasattr(env, "venv"):
            raise TypeError(f"expected a wrapped TrackKeepingSB3VecEnv or MixtureVecEnv, got {type(venv).__name__}")
        env = env.venv
    return env


def adapters(venv: VecEnv) -> list[tuple[slice, TrackKeepingSB3VecEnv]]:
    """(its ships, the adapter) of each batched env under a stack of wrappers: the one adapter, or a mixture's parts."""
    base = base_env(venv)
    if isinstance(base, MixtureVecEnv):
        return list(zip(base.slices, base.parts))
    return [(slice(0, base.num_envs), base)]


def ship_env_names(venv: VecEnv) -> list[str]:
    """The config name each ship of the vector runs."""
    return [a.venv.config.name for ships, a in adapters(venv) for _ in range(ships.stop - ships.start)]


class ShieldVecEnv(VecEnvWrapper):
    """Projects every rpm command onto the torque-feasible set (agents.shield.RpmShield) before the step.

    The shield reads the torque meter and the shaft rate from the last observation (the columns a controller
    sees), so the benchmark's shielded policy (agents.sb3_policy) gets exactly the training's shield. Each
    ``infos[i]`` reports ``shield_projected`` (bool), ``shield_requested_rpm`` and ``shield_feasible_rpm``;
    ``last_projection`` holds the arrays, ``projections`` / ``steps`` count them. Its model is the training env's
    own vessel (``shield_model('env', ...)``: the nominal trawler of configs/envs/trackkeeping.yaml), which is the
    benchmark shield's default ``shield.vessel`` (agents.sb3_policy), so the policy meets the shield it trained with.
    On a mixture, each part's ships get the shield of that part's vessel and action scaling (``parts``: ships,
    shield, scales); ``shield`` and ``scales`` are the first part's.
    """

    def __init__(self, venv: VecEnv, margin: float = 0.05) -> None:
        super().__init__(venv)
        self.parts = []
        for ships, adapter in adapters(venv):
            core = adapter.venv.core
            scales = dict(core.scales)
            self.parts.append((ships, RpmShield.from_scales(shield_model(ENV, core.model), scales, margin), scales))
        _, self.shield, self.scales = self.parts[0]
        self._obs: Optional[np.ndarray] = None
        self.last_projection: Optional[Projection] = None
        self.projections = 0
        self.steps = 0

    def reset(self) -> np.ndarray:
        self._obs = self.venv.reset()
        return self._obs

    def step_async(self, actions: np.ndarray) -> None:
        if self._obs is None:
            raise RuntimeError("ShieldVecEnv: step before reset")
        if len(self.parts) == 1:
            projection = self.shield.project_obs(actions, self._obs, self.scales)
        else:
            actions = np.asarray(actions)
            projection = Projection.concatenate([shield.project_obs(actions[ships], self._obs[ships], scales)
                                                 for ships, shield, scales in self.parts])
        self.last_projection = projection
        self.projections += int(projection.projected.sum())
        self.steps += projection.projected.size
        self.venv.step_async(projection.actions)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        p = self.last_projection
        requested, feasible = p.requested_rps * 60.0, p.feasible_rps * 60.0
        for i, info in enumerate(infos):
            info["shield_projected"] = bool(p.projected[i])
            info["shield_requested_rpm"] = float(requested[i])
            info["shield_feasible_rpm"] = float(feasible[i])
        self._obs = obs
        return obs, rewards, dones, infos


class ResidualVecEnv(VecEnvWrapper):
    """The residual policy's environment (agents.residual): the policy's action is a correction to the base
    controller's, and its observation has the base actions appended.

    Each part of a mixture has its own base controller, built for that part's track and vessel. A ship whose episode
    ends is restarted in its base controller (``reset_ships``) and its next base action is computed on the new
    episode's first observation with the instruments of the ship at rest. ``infos[i]["terminal_observation"]``
    (what SB3 bootstraps a cut episode's value from) gains the base action the ship last took, since the base is
    not asked again for an episode that has ended. Put it above the shield, which then projects the summed action.
    """

    def __init__(self, venv: VecEnv, spec: ResidualSpec, source: str = "<training config>") -> None:
        self.parts = [(ships, adapter, ResidualBase(spec, ControllerContext.from_env(adapter.venv), source))
                      for ships, adapter in adapters(venv)]
        act_dim = venv.action_space.shape[0]
        box = venv.observation_space
        space = spaces.Box(np.concatenate([box.low, -np.ones(act_dim, np.float32)]),
                           np.concatenate([box.high, np.ones(act_dim, np.float32)]), dtype=np.float32)
        super().__init__(venv, observation_space=space)
        self._base: Optional[np.ndarray] = None

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        for ships, adapter, base in self.parts:
            base.reset(adapter.num_envs)
        self._base = np.concatenate([base.act(obs[ships], reset_instruments(adapter.venv))
                                     for ships, adapter, base in self.parts])
        return ResidualBase.observe(obs, self._base)

    def step_async(self, actions: np.ndarray) -> None:
        if self._base is None:
            raise RuntimeError("ResidualVecEnv: step before reset")
        self.venv.step_async(self.parts[0][2].combine(self._base, actions))

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        last, pieces = self._base, []
        for ships, adapter, base in self.parts:
            instruments = instrument_info(adapter.last_info)
            ended = np.asarray(dones[ships], dtype=bool)
            if ended.any():
                rows = np.flatnonzero(ended)
                rest = instrument_info(adapter.venv.core.rest_info(rows))
                instruments = {key: column.copy() for key, column in instruments.items()}  # not the adapter's arrays
                for key, column in instruments.items():
                    column[rows] = rest[key]
                base.reset_ships(ended)
            pieces.append(base.act(obs[ships], instruments))
        self._base = np.concatenate(pieces)
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = ResidualBase.observe(infos[i]["terminal_observation"][None], last[i:i + 1])[0]
        return ResidualBase.observe(obs, self._base), rewards, dones, infos


MONITOR_FILE = "monitor.csv"
MONITOR_EXTRA_KEYS = ("cost", "is_success")  # beside SB3's r, l, t


class MonitorCsv:
    """A run's ``monitor.csv`` in stable-baselines3's Monitor format, one row per finished training episode.

    The first line is ``#{"t_start": <unix s>, "env_id": <env config name>}``, then the header ``r,l,t,cost,is_success``:
    the episode's raw (unnormalised) return, its length in steps, the wall time of its end in s after t_start,
    its cost (s of shaft overload) and success; ``stable_baselines3.common.results_plotter.load_results(run)`` and
    ``ts2xy`` read it. An existing file is appended to under its own header and t_start (a resumed run), the
    rows written through SB3's own ResultsWriter. ``count``: the data rows in the file.
    """

    def __init__(self, path: Path, env_id: str) -> None:
        path = Path(path)
        if path.is_file():
            self.t_start, self.count = self._read_existing(path)
            self.writer = ResultsWriter(str(path), extra_keys=MONITOR_EXTRA_KEYS, override_existing=False)
        else:
            self.t_start, self.count = time.time(), 0
            self.writer = ResultsWriter(str(path), header={"t_start": self.t_start, "env_id": env_id},
                                        extra_keys=MONITOR_EXTRA_KEYS)

    @staticmethod
    def _read_existing(path: Path) -> tuple[float, int]:
        """(t_start of the header, data rows) of an existing monitor file; ConfigError naming it if it is not one."""
        lines = path.read_text().splitlines()
        if len(lines) < 2 or not lines[0].startswith("#") or lines[1].split(",")[:3] != ["r", "l", "t"]:
            raise ConfigError(f"{path}: not a stable-baselines3 monitor file (#{{json header}} then r,l,t,...)")
        return float(json.loads(lines[0][1:])["t_start"]), len(lines) - 2

    def write(self, episodes: Sequence[dict[str, Any]], success: Sequence[bool]) -> None:
        """One row per ended episode: ``episodes`` are the adapter's ``info["episode"]`` dicts (r, l, cost)."""
        t = round(time.time() - self.t_start, 6)
        for ep, ok in zip(episodes, success):
            self.writer.write_row({"r": round(float(ep["r"]), 6), "l": int(ep["l"]), "t": t,
                                   "cost": round(float(ep["cost"]), 6), "is_success": bool(ok)})
            self.count += 1

    def close(self) -> None:
        self.writer.close()


class EpisodeMonitor(VecEnvWrapper):
    """Per-episode return, cost, length, RMS cross-track after ``settle_s`` and success of the training ships.

    Finished episodes collect in ``finished`` (a list of agents.training.episodes results, each with ``env_config``,
    the config name of each episode's ship; callers drain them), and go to ``monitor_file`` (a MonitorCsv) when one
    is set. On a mixture every ship has its part's config (``ship_env``); the parts share one control interval.
    """

    def __init__(self, venv: VecEnv, settle_s: float = 60.0, monitor_file: Optional[MonitorCsv] = None) -> None:
        super().__init__(venv)
        self.base = base_env(venv)
        self.ship_env = np.array(ship_env_names(venv), dtype=object)
        self.stats = EpisodeStats(self.num_envs, settle_s, adapters(venv)[0][1].venv.core.dt)
        self.finished: list[dict[str, np.ndarray]] = []
        self.monitor_file = monitor_file

    def reset(self) -> np.ndarray:
        self.stats = EpisodeStats(self.num_envs, self.stats.settle_s, self.stats.dt)
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        cost = np.array([i["cost"] for i in infos], dtype=np.float64)
        cross = np.array([i["cross_track_m"] for i in infos], dtype=np.float64)
        self.stats.step(np.asarray(rewards, dtype=np.float64), cost, cross)
        if dones.any():
            ships = np.flatnonzero(dones)
            success = np.array([bool(infos[i]["is_success"]) for i in ships])
            self.finished.append({**self.stats.finish(ships, success), "env_config": self.ship_env[ships]})
            if self.monitor_file is not None:
                self.monitor_file.write([infos[i]["episode"] for i in ships], success)
        return obs, rewards, dones, infos

    def close(self) -> None:
        if self.monitor_file is not None:
            self.monitor_file.close()
        self.venv.close()

    def drain(self) -> list[dict[str, np.ndarray]]:
        """The episodes finished since the last drain."""
        out, self.finished = self.finished, []
        return out
