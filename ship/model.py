"""The assembled ship model: components built from a vessel config, and the equations of motion.

The state, command and environment layouts are ship.layout (re-exported here).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import units
from .config import VesselConfig, load_vessel_config
from .current_load import CurrentLoad, relative_current
from .hull import build_hull
from .layout import COMMANDS, ENV_IDX, ENVIRONMENT, IDX, KINEMATIC, STATE
from .overload import engine_load_ratio, overload_excess_rate, overload_indicator
from .plant import MODES, Engine, build_engine
from .propeller import Propeller, build_propeller
from .propulsors import Inflow as PropellerInflow
from .propulsors import PropellerSet
from .rudder import RudderInflow, build_rudder
from .thruster import AzimuthThruster, build_thruster
from .trawl import TRAWLS, build_trawl
from .waves import WaveDrift
from .wind import WIND_MODELS, relative_wind
from .xp import numpy_ops

FORCE_COMPONENTS = ("hull", "propeller", "rudder", "thruster", "trawl", "wind", "wave_drift", "current")


@dataclass(frozen=True)
class ModelOptions:
    """Scenario-level choices of load models (DESIGN principle 4), by name.

    wind_model: 'dnv' (DNV-ST-0111 Level 1), 'isherwood' or 'blendermann'.
    current: 'relative_velocity' (hydrodynamic forces on the velocity through the water; default) or
        'load' (paper 004 eq 19: a DNV current load on a model that ignores current in the kinematics).
        Never both: that would count the current twice.
    trawl_model: None (the vessel's), 'towed_gear', 'quasi_static_gear', 'taut' or 'constant_pull' (ship.trawl).
    thrust_command_limit: None (the thruster's effective maximum) or a larger limit in N, for capability
        searches that ask how much thrust a case would need beyond the installed unit.
    thruster_supply: True (the vessel's ``thruster.supply``: the PTO charges the engine and caps the thrust) or
        False (the power comes from outside the model, as in paper 004's analyses).
    """

    wind_model: str = "dnv"
    current: str = "relative_velocity"
    trawl_model: Optional[str] = None
    thrust_command_limit: Optional[float] = None
    engine_mode: Optional[str] = None
    thruster_supply: bool = True

    def __post_init__(self) -> None:
        WIND_MODELS.get(self.wind_model)
        if self.current not in ("relative_velocity", "load"):
            raise ValueError(f"current treatment must be 'relative_velocity' or 'load', got {self.current!r}")
        if self.trawl_model is not None and self.trawl_model not in TRAWLS.names():
            raise ValueError(f"trawl model must be one of {TRAWLS.names()}, got {self.trawl_model!r}")
        if self.engine_mode not in (None, *MODES):
            raise ValueError(f"engine mode must be one of {MODES}, got {self.engine_mode!r}")

    @property
    def tag(self) -> str:
        limit = "" if self.thrust_command_limit is None else f"_T{self.thrust_command_limit:.0f}"
        engine = "" if self.engine_mode is None else f"_{self.engine_mode}"
        supply = "" if self.thruster_supply else "_outside"
        return f"{self.wind_model}_{self.current}_{self.trawl_model or 'default'}{limit}{engine}{supply}"


@dataclass(frozen=True)
class MassProperties:
    mass: float  # kg
    m_x: float  # kg, surge added mass
    m_y: float  # kg, sway added mass
    j_z: float  # kg m^2, yaw added inertia
    i_zg: float  # kg m^2, yaw inertia about G
    x_g: float  # m


@dataclass(frozen=True)
class Limits:
    rudder_max: float  # rad
    rudder_rate: float  # rad/s
    n_max: float  # rev/s
    n_rate: float  # rev/s^2


def inflow_angle(xp, u, v, r, x):
    """Geometric inflow angle at longitudinal position x: atan2(-(v + x r), u), rad.

    To first order this is beta - x' r' (paper 004 eq 12, MMG beta_P); it stays finite at U = 0.
    """
    return xp.atan2(-(v + x * r), u)


class ShipModel:
    """One vessel's force models and equations of motion, written once against the xp namespace."""

    def __init__(self, cfg: VesselConfig, options: ModelOptions | None = None) -> None:
        self.cfg = cfg
        self.options = options or ModelOptions()
        h = cfg.hull
        rho = cfg.water.density_kg_m3
        self.lpp, self.beam, self.density = h.lpp_m, h.beam_m, rho
        self.hull = build_hull(h, rho, cfg.water.kinematic_viscosity_m2_s)
        scale = 0.5 * rho * h.lpp_m**2 * h.draught_m
        mass = h.displacement_t * 1000.0
        self.mass = MassProperties(
            mass=mass,
            m_x=h.added_mass.m_x * scale,
            m_y=h.added_mass.m_y * scale,
            j_z=h.added_mass.j_z * scale * h.lpp_m**2,
            i_zg=mass * (h.yaw_gyradius_lpp * h.lpp_m) ** 2,
            x_g=h.x_g_m,
        )
        p = cfg.propeller
        self.pitch = (p.pitch_ratio or 0.0) * p.diameter_m
        self.exact_mmg_angles = h.model == "mmg_cubic"
        t = p.thrust_deduction if isinstance(p.thrust_deduction, float) else 0.0
        self.propeller: Propeller = build_propeller(p, rho, h.lpp_m, t)
        self.propellers = PropellerSet(p, self.propeller, rho)
        self.rudder = build_rudder(cfg.rudder, h.lpp_m, rho, p.diameter_m, self.pitch, p.wake.w_p0)
        thruster_cfg = cfg.thruster
        if thruster_cfg is not None and not self.options.thruster_supply:
            thruster_cfg = thruster_cfg.model_copy(update={"supply": None})
        self.thruster: Optional[AzimuthThruster] = (
            build_thruster(thruster_cfg, h.lpp_m, cfg.engine.rated_rpm / 60.0 if cfg.engine else None) if thruster_cfg else None)
        if self.thruster is not None and self.options.thrust_command_limit is not None:
            self.thruster = dataclasses.replace(self.thruster, command_limit=self.options.thrust_command_limit)
        trawl_cfg = cfg.trawl
        if trawl_cfg is not None and self.options.trawl_model is not None:
            trawl_cfg = trawl_cfg.model_copy(update={"model": self.options.trawl_model})
        self.trawl = build_trawl(trawl_cfg, h.lpp_m) if trawl_cfg else None
        loads = cfg.environment_loads
        self.wind = WIND_MODELS.get(self.options.wind_model)(loads.windage, h.lpp_m, beam=h.beam_m) if loads else None
        self.wave_drift = WaveDrift(loads.wave_drift, h.lpp_m, h.beam_m, rho) if loads else None
        self.current_load = (CurrentLoad(loads.current_load, h.lpp_m, h.beam_m, h.draught_m, rho)
                             if loads and self.options.current == "load" else None)
        self.default_pull = units.tonnes_force_to_n(cfg.trawl.pull_t) if cfg.trawl else 0.0
        engine_cfg = cfg.engine
        if engine_cfg is not None and self.options.engine_mode is not None:
            engine_cfg = engine_cfg.model_copy(update={"mode": self.options.engine_mode})
        self.engine: Optional[Engine] = build_engine(engine_cfg)
        shaft = () if self.engine is None or self.engine.mode == "ideal" else ("n", "governor")
        if shaft and self.propellers.twin:
            shaft += ("n_2", "governor_2")
        self.integrated = KINEMATIC + (self.trawl.states if self.trawl is not None else ()) + shaft
        if not isinstance(p.thrust_deduction, float):  # derived from the self-propulsion point, with everything built
            t = derive_thrust_deduction(self, p.thrust_deduction)
            self.propeller = build_propeller(p, rho, h.lpp_m, t)
            self.propellers = PropellerSet(p, self.propeller, rho)
        self.limits = Limits(
            rudder_max=math.radians(cfg.rudder.max_angle_deg),
            rudder_rate=math.radians(cfg.rudder.rate_deg_s),
            n_max=units.rpm_to_rps(p.rpm_max),
            n_rate=units.rpm_to_rps(p.rpm_rate_rpm_s),
        )

    # ------------------------------------------------------------------ forces
    def forces(self, xp, s: dict, env: dict, substep=None) -> dict:
        """All force components (N, N m, body axes) and propeller diagnostics for state ``s``.

        ``s`` maps the names of STATE to arrays (or symbols), ``env`` the names of ENVIRONMENT. With a trawl:
        ``warp_tension`` (N, on the ship) and ``gear_rates`` (the rates of the trawl's states; ``substep`` as
        in ``derivatives``).
        """
        psi, u, v, r = s["psi"], s["u"], s["v"], s["r"]
        c, sn = xp.cos(psi), xp.sin(psi)
        if self.options.current == "relative_velocity":
            u_c = env["current_north"] * c + env["current_east"] * sn
            v_c = -env["current_north"] * sn + env["current_east"] * c
            ur, vr = u - u_c, v - v_c
        else:  # the current acts as a load only (paper 004 eq 19)
            ur, vr = u, v
        U = xp.sqrt(ur * ur + vr * vr + 1e-12)
        beta = xp.atan2(-vr, ur)
        prop = self.propeller
        if self.exact_mmg_angles:  # MMG standard: beta_P = beta - x'_P r'
            beta_p = beta - prop.x * r / U
        else:
            beta_p = inflow_angle(xp, ur, vr, r, prop.x)
        one_minus_wp, wake_ratio = prop.wake(xp, beta_p)
        props = self.propellers.evaluate(xp, PropellerInflow(ur, vr + prop.x * r, r * self.lpp / U, one_minus_wp, wake_ratio), s)
        shafts = props["shafts"]
        k = len(shafts)
        thrust = sum(sh["thrust"] for sh in shafts)
        torque = shafts[0]["torque"] if k == 1 else xp.fmax(shafts[0]["torque"], shafts[1]["torque"])
        # the rudder sees the mean slipstream of the shafts (one equivalent rudder on a twin screw)
        J = sum(sh["J"] for sh in shafts) / k
        u_p = sum(sh["u_p"] for sh in shafts) / k
        n = sum(s[name] for name in self.propellers.states) / k
        out = {"ur": ur, "vr": vr, "U": U, "beta": beta, "J": J, "prop_thrust": thrust, "prop_torque": torque,
               "shaft_torques": [sh["torque"] for sh in shafts]}
        out["hull"] = self.hull.forces(xp, ur, vr, r)
        out["propeller"] = props["forces"]
        inflow = RudderInflow(u=ur, v=vr, r=r, U=U, beta=beta, n=n, u_p=u_p, one_minus_wp=one_minus_wp,
                              wake_ratio=wake_ratio, kt=prop.chart.thrust_coefficient(xp, J, 0.0 * J), J=J)
        out["rudder"] = self.rudder.forces(xp, inflow, s["delta"])
        if self.thruster is not None:
            th = self.thruster
            eng = self.engine
            spare = (eng.torque_limit(xp, s["n"]) - shafts[0]["torque"] - th.engine_reserve * eng.rated_torque
                     if eng is not None else 0.0 * u)
            # the PTO hangs on the first (or only) shaft; the thruster makes the thrust its delivered power pays for
            out["pto_torque"], delivered = th.pto_share(xp, s["thrust"], s["n"], spare)
            out["thruster"] = th.forces(xp, s["azimuth"], delivered)
            out["thruster_thrust"] = delivered + 0.0 * u
            out["thruster_power"] = th.motor_power(xp, delivered)
        if self.wind is not None:
            speed, angle = relative_wind(xp, env["wind_speed"], env["wind_from"], psi, u, v)
            out["wind"] = self.wind.forces(xp, speed, angle)
        if self.wave_drift is not None:
            out["wave_drift"] = self.wave_drift.forces(xp, env["wave_hs"], env["wave_tp"], env["wave_from"] - psi)
        if self.current_load is not None:
            speed, angle = relative_current(xp, env["current_north"], env["current_east"], psi)
            out["current"] = self.current_load.forces(xp, speed, angle)
        if self.trawl is not None:
            trawl = self.trawl.loads(xp, s, self._water(env), substep)
            out["trawl"], out["gear_rates"], out["warp_tension"] = trawl.forces, trawl.rates, trawl.tension
        return out

    def trawl_speed(self, xp, s: dict, env: dict, forces: dict):
        """The gear's speed through the water (m/s), as a flow sensor in the trawl reads it: its ground velocity (the
        rate of its position states) minus the current at the gear. A trawl without gear states (``constant_pull``,
        or no trawl) reads the ship's speed through the water |V_w|, which the steady tow gives the gear too."""
        rates = forces.get("gear_rates", {})
        if "gear_x" not in rates:
            return xp.sqrt(forces["ur"] * forces["ur"] + forces["vr"] * forces["vr"])
        water = self._water(env)
        wn, we = rates["gear_x"] - water["current_north"], rates["gear_y"] - water["current_east"]
        return xp.sqrt(wn * wn + we * we)

    def _water(self, env: dict) -> dict:
        """The environment as the trawl gear sees it: with the current as a load only, the water is at rest."""
        if self.options.current == "relative_velocity":
            return env
        return dict(env, current_north=0.0 * env["current_north"], current_east=0.0 * env["current_east"])

    def derivatives(self, xp, s: dict, env: dict, substep=None) -> dict:
        """Time derivatives of the integrated states (paper 004 eq 1 in MMG form, physics.md section 2).

        ``substep`` (s): the RK4 substep the rates are for, which the towed gear's inertia floor needs
        (ship.trawl); None gives the continuous dynamics.
        """
        f = self.forces(xp, s, env, substep)
        X = Y = N = 0.0
        for name in FORCE_COMPONENTS:
            if name in f:
                fx, fy, fn = f[name]
                X, Y, N = X + fx, Y + fy, N + fn
        mp = self.mass
        m, xg = mp.mass, mp.x_g
        ur, vr, r = f["ur"], f["vr"], s["r"]
        du = (X + (m + mp.m_y) * vr * r + xg * m * r * r) / (m + mp.m_x)
        # [[m + m_y, xg m], [xg m, I]] [dv, dr] = [Y - (m + m_x) u_r r, N - xg m u_r r]
        a11, a12 = m + mp.m_y, xg * m
        a22 = mp.i_zg + xg * xg * m + mp.j_z
        b1 = Y - (m + mp.m_x) * ur * r
        b2 = N - xg * m * ur * r
        det = a11 * a22 - a12 * a12
        dv = (a22 * b1 - a12 * b2) / det
        dr = (a11 * b2 - a12 * b1) / det
        psi, u, v = s["psi"], s["u"], s["v"]
        c, sn = xp.cos(psi), xp.sin(psi)
        out = {"x": u * c - v * sn, "y": u * sn + v * c, "psi": r, "u": du, "v": dv, "r": dr}
        load = engine_load_ratio(self, f, u)
        out["overload_time"] = overload_indicator(xp, load)
        out["overload_excess"] = overload_excess_rate(xp, load)
        eng = self.engine
        if eng is not None and eng.mode != "ideal":
            pto = (f.get("pto_torque", 0.0),) + (0.0,) * (len(f["shaft_torques"]) - 1)
            for name, gov, q_prop, q_pto in zip(self.propellers.states, ("governor", "governor_2"), f["shaft_torques"], pto):
                q_engine, out[gov] = eng.torque(xp, s[name], s["n_ref"], s[gov])
                out[name] = eng.shaft_acceleration(q_engine, q_prop + q_pto)
        out.update(f.get("gear_rates", {}))
        return out

    # ------------------------------------------------------------------ helpers
    def initial_state(self, speed: float, n: float, psi: float = 0.0, n_ships: int = 1, env: np.ndarray | None = None) -> np.ndarray:
        """Ships at the origin heading ``psi`` (rad), surging at ``speed`` (m/s) through the water, propeller at ``n`` (rev/s).

        With ``env`` (N, len(ENVIRONMENT)) and the current in the relative velocity, the ships already drift
        with the current (ground velocity = velocity through the water + current), as a ship long in it would.
        """
        state = np.zeros((n_ships, len(STATE)))
        state[:, IDX["psi"]] = psi
        state[:, IDX["u"]] = speed
        state[:, IDX["n"]] = n
        state[:, IDX["n_ref"]] = n
        state[:, IDX["n_2"]] = n
        if env is not None and self.options.current == "relative_velocity":
            cn, ce = env[:, ENV_IDX["current_north"]], env[:, ENV_IDX["current_east"]]
            state[:, IDX["u"]] += cn * np.cos(psi) + ce * np.sin(psi)
            state[:, IDX["v"]] += -cn * np.sin(psi) + ce * np.cos(psi)
        env = env if env is not None else self.environment(n_ships)
        if self.trawl is not None:
            water = self._water({name: env[:, i] for i, name in enumerate(ENVIRONMENT)})
            self.trawl.initial_gear(state, np.column_stack([water[name] for name in ENVIRONMENT]), IDX, ENV_IDX)
        return self.balance_governor(state, env)

    def balance_governor(self, state: np.ndarray, env: np.ndarray) -> np.ndarray:
        """Set the governor states so the engine holds the present propeller torque (a run starts in balance)."""
        if self.engine is None:
            return state
        f = self.forces(numpy_ops, {n: state[:, i] for i, n in enumerate(STATE)}, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})
        q = np.broadcast_to(f["prop_torque"] + f.get("pto_torque", 0.0), state.shape[:1])
        state[:, IDX["governor"]] = self.engine.initial_governor(state[:, IDX["n"]], q)
        state[:, IDX["governor_2"]] = state[:, IDX["governor"]]
        return state

    def environment(self, n_ships: int = 1, pull: float | None = None, current=(0.0, 0.0)) -> np.ndarray:
        """Calm-water environment inputs per ship (current north/east in m/s, pull in N; default pull from the vessel)."""
        env = np.zeros((n_ships, len(ENVIRONMENT)))
        env[:, ENV_IDX["current_north"]], env[:, ENV_IDX["current_east"]] = current
        env[:, ENV_IDX["pull"]] = self.default_pull if pull is None else pull
        env[:, ENV_IDX["wave_tp"]] = 10.0  # any positive period: Hs = 0 gives no drift
        return env

    @property
    def max_thrust(self) -> float:
        return self.thruster.max_thrust if self.thruster else 0.0


def derive_thrust_deduction(model: ShipModel, point) -> float:
    """t from the self-propulsion condition (1 - t) T = R_T + F_trawl (paper 004 section 2.3), straight ahead in calm
    water, with the model's propellers built with t = 0."""
    xp = numpy_ops
    n = units.rpm_to_rps(point.rpm)
    s = {name: np.zeros(1) for name in STATE}
    s.update(u=np.array([units.knots_to_ms(point.speed_kn)]), n=np.array([n]), n_2=np.array([n]), n_ref=np.array([n]))
    f = model.forces(xp, s, dict(zip(ENVIRONMENT, model.environment(1, pull=0.0).T)))
    return 1.0 - (-float(f["hull"][0][0]) + units.tonnes_force_to_n(point.pull_t)) / float(f["prop_thrust"][0])


def load_model(vessel, options: ModelOptions | None = None) -> ShipModel:
    """Build the ship model of a vessel: a name (``trawler``), a YAML path or a parsed VesselConfig."""
    cfg = vessel if isinstance(vessel, VesselConfig) else load_vessel_config(vessel)
    return ShipModel(cfg, options)


__all__ = ["COMMANDS", "ENVIRONMENT", "ENV_IDX", "FORCE_COMPONENTS", "IDX", "KINEMATIC", "STATE", "ModelOptions", "ShipModel", "load_model"]
