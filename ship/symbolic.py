"""The symbolic model bundle: the ship model's own force code traced on CasADi symbols, for controllers.

One object (``SymbolicModel``) holds what a model-based controller (mpc/) or a code generator needs:
the step functions, the continuous dynamics, the signals a controller constrains or reports, and the
names and dimensions of the vectors. It is built from a ``ShipModel`` - so from a vessel config and a
``ModelOptions`` - and an xp namespace: a controller gets a *different configuration* of the one model
(other load-model options, a smooth namespace for an NLP solver), never a second copy (DESIGN principle 1).

Vectors (column order of ship.layout): x = STATE, u = COMMANDS, p = ENVIRONMENT. Units SI.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .integrator import as_mapping, substeps
from .layout import COMMANDS, ENVIRONMENT, STATE
from .model import ModelOptions, ShipModel, load_model
from .overload import engine_load_ratio, overload_margin, power_ratio, propeller_torque_ratio
from .xp import casadi_ops

SIGNALS = ("shaft_torque_ratio", "engine_load_ratio", "overload_margin", "prop_thrust_N", "prop_torque_Nm", "thruster_power_ratio",
           "u_water_ms", "v_water_ms")


def step_function(model: ShipModel, name: str, count: int, dt: float | None, xp=casadi_ops) -> ca.Function:
    """SX function name(x, u, p[, dt]) -> x_next: ``count`` RK4 substeps (commands held); dt (s) baked in if given."""
    x = ca.SX.sym("x", len(STATE))
    u = ca.SX.sym("u", len(COMMANDS))
    p = ca.SX.sym("p", len(ENVIRONMENT))
    h = ca.SX.sym("dt") if dt is None else dt
    cols = substeps(xp, model, ca.vertsplit(x), ca.vertsplit(u), ca.vertsplit(p), h, count)
    inputs = [x, u, p] + ([h] if dt is None else [])
    return ca.Function(name, inputs, [ca.vertcat(*cols)], ["x", "u", "p"] + (["dt"] if dt is None else []), ["x_next"])


def _dynamics_function(model: ShipModel, name: str, xp) -> ca.Function:
    """SX function name(x, p) -> dx/dt over STATE; actuator states held at their values (derivative 0)."""
    x = ca.SX.sym("x", len(STATE))
    p = ca.SX.sym("p", len(ENVIRONMENT))
    d = model.derivatives(xp, as_mapping(STATE, ca.vertsplit(x)), as_mapping(ENVIRONMENT, ca.vertsplit(p)))
    return ca.Function(name, [x, p], [ca.vertcat(*[d.get(n, 0.0) + 0.0 * x[0] for n in STATE])], ["x", "p"], ["xdot"])


def _signals_function(model: ShipModel, name: str, xp) -> ca.Function:
    """SX function name(x, p) -> the SIGNALS, each a scalar output named as in SIGNALS."""
    x = ca.SX.sym("x", len(STATE))
    p = ca.SX.sym("p", len(ENVIRONMENT))
    s = as_mapping(STATE, ca.vertsplit(x))
    f = model.forces(xp, s, as_mapping(ENVIRONMENT, ca.vertsplit(p)))
    like = s["u"]
    values = {
        "shaft_torque_ratio": propeller_torque_ratio(model, f, like),
        "engine_load_ratio": engine_load_ratio(model, f, like),
        "overload_margin": overload_margin(model, f, like),
        "prop_thrust_N": f["prop_thrust"] + 0.0 * like,
        "prop_torque_Nm": f["prop_torque"] + 0.0 * like,
        "thruster_power_ratio": power_ratio(xp, model, f["thruster_thrust"] if "thruster_thrust" in f else s["thrust"]),
        "u_water_ms": f["ur"],
        "v_water_ms": f["vr"],
    }
    return ca.Function(name, [x, p], [values[n] for n in SIGNALS], ["x", "p"], list(SIGNALS))


@dataclass(frozen=True)
class SymbolicModel:
    """A ship model on CasADi symbols.

    substep(x, u, p, dt) -> x_next       one RK4 substep of dt (s), actuators on their exact rate-limited paths
    control_step(x, u, p) -> x_next      one control interval (the vessel's substeps, commands held)
    dynamics(x, p) -> xdot               continuous dynamics of STATE at fixed actuator states
    signals(x, p) -> SIGNALS             torque ratio, overload margin, propeller thrust/torque, thruster power, water velocity
    """

    model: ShipModel
    xp_name: str
    substep: ca.Function
    control_step: ca.Function
    dynamics: ca.Function
    signals: ca.Function
    state_names: tuple[str, ...] = STATE
    command_names: tuple[str, ...] = COMMANDS
    environment_names: tuple[str, ...] = ENVIRONMENT
    signal_names: tuple[str, ...] = SIGNALS

    @property
    def nx(self) -> int:
        return len(self.state_names)

    @property
    def nu(self) -> int:
        return len(self.command_names)

    @property
    def np(self) -> int:
        return len(self.environment_names)

    @property
    def control_interval_s(self) -> float:
        return self.model.cfg.integration.control_interval_s

    @property
    def substep_s(self) -> float:
        return self.model.cfg.integration.substep_s


def build_symbolic(model: ShipModel | str, options: ModelOptions | None = None, xp=casadi_ops, name: str = "ship") -> SymbolicModel:
    """The bundle of ``model`` (a ShipModel, or a vessel name/path built with ``options``) in namespace ``xp``."""
    if not isinstance(model, ShipModel):
        model = load_model(model, options)
    elif options is not None and options != model.options:
        model = ShipModel(model.cfg, options)
    integ = model.cfg.integration
    count = int(round(integ.control_interval_s / integ.substep_s))
    return SymbolicModel(
        model=model,
        xp_name=getattr(xp, "name", "xp"),
        substep=step_function(model, f"{name}_sub", 1, None, xp),
        control_step=step_function(model, f"{name}_ctrl", count, integ.substep_s, xp),
        dynamics=_dynamics_function(model, f"{name}_dynamics", xp),
        signals=_signals_function(model, f"{name}_signals", xp),
    )
