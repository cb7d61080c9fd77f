"""Actions: Box [-1, 1]^n float32 to the plant's commands (rudder rad, rpm rev/s, azimuth rad, thrust N).

    a[0] rudder       delta_cmd = a0 * rudder_max                          (35 deg; > 0 to starboard)
    a[1] rpm          n_cmd = rpm_lo + (a1 + 1)/2 (rpm_hi - rpm_lo)          (default 76-100 rpm: a1 = 0 is 88 rpm)
    a[2] thrust_ahead     thruster force vector (F_x, F_y) = T_max (a2, a3), body axes: ahead and to starboard,
    a[3] thrust_starboard the vector's length clipped to T_max (the unit disc)

The rudder and rpm commands then move at the plant's rates (2.32 deg/s, 10 rpm/s); the thruster's azimuth
slews at 12 deg/s and its thrust lags 5 s (ship.integrator). An action outside [-1, 1] is clipped
componentwise and counted (``info["clipped_actions"]``); a NaN or infinite action raises ValueError.

Why the thruster is a force vector, not (angle, thrust): the policy asks for what it wants, a force, and the
map is continuous everywhere; the zero action is zero force (the neutral action of the other components
too: amidships, trawling rpm); Gaussian exploration noise becomes isotropic noise in force; and there is no
seam at +-180 deg, where an angle action would ask the policy to jump from +1 to -1 for a small change of
direction. The one discontinuity of a vector, its direction at zero length, is removed by a deadband: below
``thruster_deadband`` x T_max the azimuth command holds the present azimuth (the pod does not chase noise),
and the observation shows the azimuth and thrust the pod actually has, so the slew lag is visible.
"""
from __future__ import annotations

import numpy as np

from ship import units
from ship.model import COMMANDS, IDX, ShipModel

from .config import ActionSpec, ConfigError

ACTION_TABLE = (  # name, command, mapping of a in [-1, 1]
    ("rudder", "rudder angle command (rad, > 0 to starboard)", "a x rudder max (35 deg); moves at 2.32 deg/s"),
    ("rpm", "propeller rate command (rev/s)", "rpm_range low + (a + 1)/2 x (high - low): default 76-100 rpm, a = 0 is 88 rpm; "
                                              "the set point moves at 10 rpm/s"),
    ("thrust_ahead", "thruster force ahead, body x (N)", "a x T_max (175 kN); (a2, a3) clipped to the unit disc; "
                                                         "azimuth held below the deadband (2 % T_max)"),
    ("thrust_starboard", "thruster force to starboard, body y (N)", "a x T_max; azimuth = atan2(a3, a2) slews at 12 deg/s, "
                                                                    "thrust lags 5 s"),
)
ACTION_NAMES_ALL = tuple(row[0] for row in ACTION_TABLE)
ACTION_MIRROR = {"rudder": -1.0, "rpm": 1.0, "thrust_ahead": 1.0, "thrust_starboard": -1.0}
"""Each component's sign in the port-starboard mirror image (envs.observations.MIRROR): the rudder and the force to
starboard change sign, the rpm and the force ahead do not."""


def action_mirror(names: tuple[str, ...]) -> tuple[float, ...]:
    """ACTION_MIRROR of the components ``names`` (``action_names``), in order."""
    return tuple(ACTION_MIRROR[name] for name in names)


def action_names(spec: ActionSpec) -> tuple[str, ...]:
    """The action's components under ``spec``: rudder and rpm, and the thruster's two with ``spec.thruster``."""
    return ACTION_NAMES_ALL if spec.thruster else ACTION_NAMES_ALL[:2]


CMD = {name: i for i, name in enumerate(COMMANDS)}


class ActionMap:
    """Validates, clips and converts a batch of actions (N, dim) to plant commands (N, len(COMMANDS))."""

    def __init__(self, model: ShipModel, spec: ActionSpec) -> None:
        if spec.thruster and model.thruster is None:
            raise ConfigError(f"key 'actions.thruster': vessel '{model.cfg.name}' has no azimuth thruster; set it false")
        lo, hi = (units.rpm_to_rps(v) for v in spec.rpm_range)
        if hi > model.limits.n_max * (1 + 1e-12):
            raise ConfigError(f"key 'actions.rpm_range': {spec.rpm_range[1]} rpm is above the vessel's maximum "
                              f"{units.rps_to_rpm(model.limits.n_max):g} rpm")
        self.spec = spec
        self.use_thruster = spec.thruster
        self.names = action_names(spec)
        self.dim = len(self.names)
        self.rudder_max = model.limits.rudder_max
        self.n_mid, self.n_half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        self.rpm_bounds = (lo, hi)  # rev/s: the propeller rates the actions reach
        self.max_thrust = model.max_thrust

    def check(self, actions: np.ndarray) -> np.ndarray:
        """The actions as a float64 (N, dim) array; raises ValueError for a wrong shape or a non-finite value and
        TypeError for anything but real numbers (complex, strings, booleans, objects)."""
        raw = np.asarray(actions)
        if raw.dtype.kind not in "iuf":
            raise TypeError(f"actions must be real numbers (float32 in [-1, 1]) with components {self.names}, got "
                            f"dtype {raw.dtype} ({np.ravel(raw)[:4].tolist()}...)")
        a = raw.astype(np.float64, copy=False)
        if a.ndim != 2 or a.shape[1] != self.dim:
            raise ValueError(f"actions must have shape (N, {self.dim}) with components {self.names}, got {np.shape(actions)}")
        if not np.isfinite(a).all():
            ship, col = np.argwhere(~np.isfinite(a))[0]
            raise ValueError(f"action '{self.names[col]}' of ship {ship} is {a[ship, col]}: actions must be finite numbers "
                             "in [-1, 1] (values outside are clipped, NaN and inf are refused)")
        return a

    def commands(self, actions: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Plant commands (N, len(COMMANDS)) and the number of clipped components per ship (N,) for checked actions."""
        a = np.maximum(np.minimum(actions, 1.0), -1.0)
        clipped = np.count_nonzero(a != actions, axis=1)
        cmd = np.zeros((a.shape[0], len(COMMANDS)))
        cmd[:, CMD["delta_cmd"]] = a[:, 0] * self.rudder_max
        cmd[:, CMD["n_cmd"]] = self.n_mid + a[:, 1] * self.n_half
        if self.use_thruster:
            fx, fy = a[:, 2], a[:, 3]
            size = np.hypot(fx, fy)
            cmd[:, CMD["thrust_cmd"]] = np.minimum(size, 1.0) * self.max_thrust
            hold = size <= self.spec.thruster_deadband
            cmd[:, CMD["azimuth_cmd"]] = np.where(hold, state[:, IDX["azimuth"]], np.arctan2(fy, fx))
        return cmd, clipped


def markdown_table() -> str:
    """The action table as Markdown (the project README carries this text; a test keeps them equal)."""
    lines = ["| # | name | command | from the action a |", "|---|---|---|---|"]
    lines += [f"| {i} | `{name}` | {what} | {how} |" for i, (name, what, how) in enumerate(ACTION_TABLE)]
    return "\n".join(lines)
