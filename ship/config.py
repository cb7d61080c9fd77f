"""Vessel configuration: YAML files loaded into typed, frozen, validated objects.

A bad file fails at load with the file, the key and the reason (DESIGN
principle 3). Units are in the key names (``_m``, ``_deg``, ``_kn``, ...):
the loader converts to SI where the model is built, not here.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import Field, model_validator

from .configbase import (  # noqa: F401  (re-exported: the config API of ship)
    CONFIG_ROOT,
    ConfigError,
    Frozen,
    available,
    format_validation_error,
    merge_over,
    parse_mapping,
    read_yaml,
    resolve_config_path,
)

VESSEL_DIR = CONFIG_ROOT / "vessels"

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Fraction = Annotated[float, Field(ge=0, lt=1)]
ChartFactor = Annotated[float, Field(gt=0.5, le=1.5)]  # a multiplier on K_T or K_Q: a change of up to 50 %


class HullDerivatives(Frozen):
    """Non-dimensional MMG hull derivatives (forces by 1/2 rho L d U^2, moments by 1/2 rho L^2 d U^2)."""

    X_vv: float
    X_vr: float = 0.0
    X_rr: float = 0.0
    X_vvvv: float = 0.0
    Y_v: float
    Y_r: float
    Y_vvv: float
    Y_vvr: float
    Y_vrr: float
    Y_rrr: float
    N_v: float
    N_r: float
    N_vvv: float
    N_vvr: float
    N_vrr: float
    N_rrr: float


class AddedMass(Frozen):
    """Non-dimensional added masses m'_x, m'_y (by 1/2 rho L^2 d) and J'_z (by 1/2 rho L^4 d)."""

    m_x: NonNegative
    m_y: NonNegative
    j_z: NonNegative


class ConstantResistance(Frozen):
    """Straight-ahead resistance as a constant coefficient R'_0 (MMG standard)."""

    model: Literal["r0"]
    r0: Positive


class IttcResistance(Frozen):
    """Viscous resistance R = 1/2 rho S u^2 [(1 + k) C_F + dC_F], C_F from ITTC 1957 (paper 004 eq 5)."""

    model: Literal["ittc1957"]
    form_factor: NonNegative
    delta_cf: float = 0.0


class CrossflowSettings(Frozen):
    """Settings of the cross-flow-drag extension of the cubic hull model."""

    quadrature_points: Annotated[int, Field(ge=4, le=32)] = 10
    basis_degree: Annotated[int, Field(ge=0, le=8)] = 4


class HullConfig(Frozen):
    model: Literal["mmg_cubic", "crossflow"]
    lpp_m: Positive
    beam_m: Positive
    draught_m: Positive
    displacement_t: Positive
    block_coefficient: Annotated[float, Field(gt=0, le=1)]
    wetted_surface_m2: Optional[Positive] = None
    x_g_m: float
    yaw_gyradius_lpp: Annotated[float, Field(gt=0, lt=1)]
    added_mass: AddedMass
    resistance: Annotated[Union[ConstantResistance, IttcResistance], Field(discriminator="model")]
    derivatives: HullDerivatives
    crossflow: CrossflowSettings = CrossflowSettings()

    @model_validator(mode="after")
    def _needs_surface(self) -> "HullConfig":
        if self.resistance.model == "ittc1957" and self.wetted_surface_m2 is None:
            raise ValueError("resistance model 'ittc1957' needs key 'hull.wetted_surface_m2': the hull's wetted "
                             "surface S in m^2 (the area of the ITTC 1957 frictional resistance)")
        return self


class ExponentialWake(Frozen):
    """w_P = w_P0 exp(k1 beta_P^2) (paper 004 eq 11)."""

    model: Literal["exponential"]
    w_p0: Fraction
    k1: float = -4.0


class MmgWake(Frozen):
    """1 - w_P = (1 - w_P0)[1 + (1 - exp(-C1 |beta_P|))(C2 - 1)] (MMG 2015)."""

    model: Literal["mmg"]
    w_p0: Fraction
    c1: float
    c2_positive: float
    c2_negative: float


class SelfPropulsionPoint(Frozen):
    """The condition the thrust deduction is derived from: (1 - t) T = R + F_pull."""

    speed_kn: Positive
    rpm: Positive
    pull_t: NonNegative


class NoAsymmetry(Frozen):
    model: Literal["none"] = "none"


class AsymmetricWake(Frozen):
    """Paper 000 eq 4-5: J = u (1 - w + dw) / (n D), dw by inner/outer shaft (Table 3), scaled in with the turn."""

    model: Literal["asymmetric_wake"]
    dw_inner: float
    dw_outer: float
    reference_yaw_rate_nd: Positive  # r' at which the Table 3 corrections apply in full (the measured turn)


class FlowStraightening(Frozen):
    """Paper 000 eq 6-9: blade-position equivalent rpm with the lateral inflow scaled by gamma."""

    model: Literal["flow_straightening"]
    gamma_inner: NonNegative
    gamma_outer_lower: NonNegative
    gamma_outer_upper: NonNegative = 1.0
    blade_positions: Annotated[int, Field(ge=4, le=72)] = 24


class ObliqueInflow(Frozen):
    """Paper 000 eq 18-24: lateral inflow v_P = v + x_P r scaled by gamma, wake by (1 + c_w); K_T(J, beta) chart."""

    model: Literal["oblique_chart"]
    gamma_inner: NonNegative = 1.0
    gamma_outer: NonNegative = 1.0
    cw_inner: float = 0.0
    cw_outer: float = 0.0


class SideForceConfig(Frozen):
    """Ribner propeller side force (paper 001), on or off, with its two correction factors."""

    enabled: bool = False
    k_s: Positive = 1.0
    k_a: Positive = 1.0


class PropellerConfig(Frozen):
    chart: Literal["b_series", "b_series_cubic_fit", "quadratic", "bemt"]
    chart_file: Optional[str] = None  # bemt: a K_T(J, beta) chart from `python -m ship.studies.bemt_chart`; None: built and cached
    shaft_offsets_m: tuple[float, ...] = (0.0,)  # y of each shaft, m (starboard +); one or two shafts
    asymmetry: Annotated[Union[NoAsymmetry, AsymmetricWake, FlowStraightening, ObliqueInflow],
                         Field(discriminator="model")] = NoAsymmetry()
    side_force: SideForceConfig = SideForceConfig()
    diameter_m: Positive
    pitch_ratio: Optional[Positive] = None
    blade_area_ratio: Optional[Positive] = None
    blades: Optional[Annotated[int, Field(ge=2, le=7)]] = None
    kt_coefficients: Optional[tuple[float, ...]] = None
    kq_coefficients: Optional[tuple[float, ...]] = None
    x_lpp: float
    wake: Annotated[Union[ExponentialWake, MmgWake], Field(discriminator="model")]
    thrust_deduction: Union[Fraction, SelfPropulsionPoint]
    rpm_max: Positive
    rpm_rate_rpm_s: Positive
    # multipliers on the open-water chart, K_T(J) x thrust_factor and K_Q(J) x torque_factor (-, 1: the chart as
    # built): a propeller whose chart differs from its design chart in service (blade roughness, fouling)
    thrust_factor: ChartFactor = 1.0
    torque_factor: ChartFactor = 1.0

    @model_validator(mode="after")
    def _chart_inputs(self) -> "PropellerConfig":
        if len(self.shaft_offsets_m) not in (1, 2):
            raise ValueError("propeller.shaft_offsets_m takes one (single screw) or two (twin screw) offsets")
        if (self.asymmetry.model == "oblique_chart") != (self.chart == "bemt"):
            raise ValueError("propeller.asymmetry 'oblique_chart' and propeller.chart 'bemt' go together")
        if self.side_force.enabled and self.blades is None:
            raise ValueError("propeller.side_force needs propeller.blades, pitch_ratio and blade_area_ratio")
        if self.chart in ("b_series", "b_series_cubic_fit", "bemt"):
            missing = [k for k in ("pitch_ratio", "blade_area_ratio", "blades") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"chart {self.chart} needs propeller.{', propeller.'.join(missing)}")
        elif self.kt_coefficients is None:
            raise ValueError("chart quadratic needs propeller.kt_coefficients (k0, k1, k2)")
        if self.chart == "bemt" and (self.thrust_factor, self.torque_factor) != (1.0, 1.0):
            raise ValueError("propeller.thrust_factor and propeller.torque_factor scale a polynomial chart "
                             "(b_series, b_series_cubic_fit, quadratic), not the tabulated bemt chart")
        return self


class InoueRudder(Frozen):
    """Inoue et al. 1981 rudder model as written in paper 004 eq 6-14."""

    model: Literal["inoue1981"]
    area_m2: Positive
    height_m: Positive
    x_lpp: float
    a_h: float
    w_r0: Fraction
    k2_port: Positive
    k2_starboard: Positive
    k3: Positive
    cs0: Positive
    delta0_deg: float = 0.0
    max_angle_deg: Annotated[float, Field(gt=0, le=90)]
    rate_deg_s: Positive


class MmgRudder(Frozen):
    """MMG 2015 standard rudder model (Yasukawa & Yoshimura 2015)."""

    model: Literal["mmg2015"]
    area_m2: Positive
    height_m: Positive
    x_lpp: float
    t_r: Fraction
    a_h: float
    x_h_lpp: float
    gamma_negative: NonNegative
    gamma_positive: NonNegative
    l_r: float
    epsilon: Positive
    kappa: Positive
    f_alpha: Positive
    max_angle_deg: Annotated[float, Field(gt=0, le=90)]
    rate_deg_s: Positive


class ThrusterNominal(Frozen):
    """DNV-ST-0111 nominal thrust T = eta1 eta2 (D P eta_M)^(2/3), N with D in m and P in kW."""

    diameter_m: Positive
    power_kw: Positive
    eta1: Positive
    eta2: Positive
    eta_m: Annotated[float, Field(gt=0, le=1)]


class ThrusterSupply(Frozen):
    """Where the thruster motor's power comes from (physics.md section 10; every field ASSUMED there, with sources).

    ``pto``: a shaft generator (power take-off) on the main engine, as on most stern trawlers of this size: the
    generator's torque loads the engine beside the propeller, so the engine load and the overload signal include
    the thruster. ``generators``: auxiliary generator sets; their capacity limits the thruster and the engine does
    not see it. Either way the power management system keeps the thruster's demand within ``capacity_kw`` (kW; a
    PTO's at the engine's rated speed, where its torque rating is reached) and, for a PTO, within the engine's spare
    torque less ``engine_reserve`` x Q_rated, which it leaves the governor to hold the rpm with (ship.thruster).
    ``efficiency``: from the engine's shaft (or the generator sets' terminals, for
    ``generators``) to the thruster motor's output, -."""

    source: Literal["pto", "generators"]
    capacity_kw: Positive
    efficiency: Annotated[float, Field(gt=0, le=1)]
    engine_reserve: Annotated[float, Field(ge=0, lt=1)] = 0.05  # pto: share of Q_rated the PMS leaves the governor


class ThrusterConfig(Frozen):
    model: Literal["azimuth"]
    x_lpp: float
    y_m: float = 0.0
    nominal: ThrusterNominal
    loss_factors: dict[str, Annotated[float, Field(gt=0, le=1)]]
    slew_rate_deg_s: Positive
    time_constant_s: Positive
    supply: Optional[ThrusterSupply] = None  # None: a power source outside the model (no charge, no cap)


TrawlModelName = Literal["towed_gear", "quasi_static_gear", "taut", "constant_pull"]  # ship.trawl.TRAWLS
WARP_FIELDS = ("warp_axial_stiffness_MN", "warp_weight_in_water_N_m")
TRAWL_FIELDS = {"towed_gear": ("gear_mass_t", "gear_added_mass_t") + WARP_FIELDS, "quasi_static_gear": WARP_FIELDS}


class TrawlConfig(Frozen):
    """Warp, gear and pull (ship.trawl). ``model``: towed_gear (gear mass on an elastic warp, towed through the
    water), quasi_static_gear (the same without the gear's inertia: the MPC's prediction form), taut (massless gear
    on a taut warp) or constant_pull (the paper's)."""

    model: TrawlModelName
    pull_t: NonNegative  # gear drag at the reference speed through the water, t
    warp_length_m: Positive  # unstretched horizontal length of warp out
    tow_point_x_lpp: float
    reference_speed_kn: Positive = 3.0
    pull_speed_exponent: Annotated[float, Field(ge=0, le=3)] = 2.0
    gear_mass_t: Optional[Positive] = None  # towed_gear: doors, ground gear, net and catch, in air
    gear_added_mass_t: Optional[NonNegative] = None  # towed_gear: water moving with the gear
    warp_axial_stiffness_MN: Optional[Positive] = None  # towed_gear: EA of the warps together
    warp_weight_in_water_N_m: Optional[Positive] = None  # towed_gear: the warps together, per metre

    def problems(self) -> list[str]:
        """What ``model`` needs that this section lacks (empty when complete): towed_gear needs the gear and warp
        fields, quasi_static_gear the warp fields, both a drag that grows with the gear's speed
        (pull_speed_exponent >= 1)."""
        if self.model not in TRAWL_FIELDS:
            return []
        found = [f"key '{key}' is required" for key in TRAWL_FIELDS[self.model] if getattr(self, key) is None]
        if self.pull_speed_exponent < 1.0:
            found.append(f"key 'pull_speed_exponent' must be >= 1 for a gear on an elastic warp, got {self.pull_speed_exponent}")
        return found

    @model_validator(mode="after")
    def _complete(self) -> "TrawlConfig":
        problems = self.problems()
        if problems:
            raise ValueError(f"trawl model '{self.model}': " + "; ".join(problems))
        return self


class BlendermannWind(Frozen):
    """Blendermann 1994 row parameters (physics.md section 8: fishing vessel)."""

    cd_t: Positive  # transverse drag coefficient
    cd_l_af: Positive  # longitudinal drag coefficient referred to the frontal area
    delta: NonNegative  # cross-force parameter
    kappa: Positive  # roll-moment parameter (not used in 3 DOF; kept with its row)


class WindageConfig(Frozen):
    """Above-water geometry for the wind load models (paper 004 Table 1 and assumptions)."""

    air_density_kg_m3: Positive = 1.226
    frontal_area_m2: Positive
    lateral_area_m2: Positive
    lateral_centroid_x_m: float  # x_L,air: centroid of the lateral area, m from midships, forward positive
    length_overall_m: Positive
    superstructure_lateral_area_m2: NonNegative  # Isherwood A_SS
    lateral_perimeter_m: Positive  # Isherwood S
    centroid_from_bow_m: Positive  # Isherwood C
    mast_groups: Annotated[int, Field(ge=0, le=10)]  # Isherwood M
    blendermann: BlendermannWind


class WaveDriftConfig(Frozen):
    """DNV-ST-0111 Level 1 mean wave drift geometry (physics.md section 8)."""

    length_os_m: Positive  # Los: longitudinal distance between the fore- and aftmost points at or below the waterline
    x_los_m: float  # x of the midpoint of Los from midships, m
    bow_angle_rad: Annotated[float, Field(gt=0, lt=1.6)]
    waterplane_area_aft_m2: Positive  # A_WLaft


class CurrentLoadConfig(Frozen):
    """DNV-ST-0111 Level 1 current load (paper 004 eq 19), used only when current is a load."""

    lateral_area_factor: Positive  # A_L,c = factor * Lpp * T
    x_lc_m: float  # x of the centroid of the underwater lateral area, m from midships


class EnvironmentLoadConfig(Frozen):
    windage: WindageConfig
    wave_drift: WaveDriftConfig
    current_load: CurrentLoadConfig


class GovernorConfig(Frozen):
    """PI governor: proportional gain from the closed-loop time constant, integral time (s)."""

    time_constant_s: Positive = 1.0
    integral_time_s: Positive = 2.0


class EngineConfig(Frozen):
    """Main engine and shaft (physics.md section 4: assumed, paper 004 gives no engine data)."""

    mcr_kw: Positive  # maximum continuous rating
    rated_rpm: Positive  # shaft speed at MCR
    mode: Literal["ideal", "constant_rpm", "constant_torque", "constant_power"] = "constant_rpm"
    shaft_inertia_kgm2: Positive
    torque_limit: tuple[tuple[NonNegative, NonNegative], ...]  # (n / n_rated, Q_max / Q_rated) nodes
    governor: GovernorConfig = GovernorConfig()
    reversible: bool = False

    @model_validator(mode="after")
    def _envelope(self) -> "EngineConfig":
        speeds = [p[0] for p in self.torque_limit]
        if len(speeds) < 2 or any(b <= a for a, b in zip(speeds, speeds[1:])):
            raise ValueError("engine.torque_limit needs at least two (n/n_rated, Q/Q_rated) nodes with increasing n/n_rated")
        return self

    @property
    def rated_torque_nm(self) -> float:
        """Q_rated = P / (2 pi n), N m."""
        return self.mcr_kw * 1e3 / (2 * math.pi * self.rated_rpm / 60.0)


class ApproachConfig(Frozen):
    """Default approach condition of manoeuvres: speed, and rpm (None: the rpm that balances surge)."""

    speed_kn: Positive
    rpm: Optional[Positive] = None
    trawl: bool = False


class IntegrationConfig(Frozen):
    substep_s: Positive
    control_interval_s: Positive

    @model_validator(mode="after")
    def _multiple(self) -> "IntegrationConfig":
        ratio = self.control_interval_s / self.substep_s
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError("integration.control_interval_s must be a whole multiple of integration.substep_s")
        return self


class WaterConfig(Frozen):
    density_kg_m3: Positive = 1025.0
    kinematic_viscosity_m2_s: Positive = 1.19e-6


class VesselConfig(Frozen):
    name: str
    description: str = ""
    water: WaterConfig = WaterConfig()
    hull: HullConfig
    propeller: PropellerConfig
    rudder: Annotated[Union[InoueRudder, MmgRudder], Field(discriminator="model")]
    thruster: Optional[ThrusterConfig] = None
    trawl: Optional[TrawlConfig] = None
    environment_loads: Optional[EnvironmentLoadConfig] = None
    engine: Optional[EngineConfig] = None
    approach: ApproachConfig
    integration: IntegrationConfig

    @model_validator(mode="after")
    def _trawl_approach(self) -> "VesselConfig":
        if self.approach.trawl and self.trawl is None:
            raise ValueError("approach.trawl is true but the vessel has no trawl section")
        return self


_UNION_TAGS = ("r0", "ittc1957", "exponential", "mmg", "inoue1981", "mmg2015", "float", "SelfPropulsionPoint",
               "none", "asymmetric_wake", "flow_straightening", "oblique_chart")


def available_vessels() -> list[str]:
    """Names of the vessel configs shipped in configs/vessels."""
    return available("vessels")


def resolve_vessel_path(name_or_path: str | Path) -> Path:
    return resolve_config_path("vessels", name_or_path)


def parse_vessel(data: Any, source: str = "<dict>") -> VesselConfig:
    """Validate a mapping as a vessel config; errors name the source, key and reason."""
    return parse_mapping(VesselConfig, data, source, "vessel", _UNION_TAGS)


def vessel_data(name_or_path: str | Path, _seen: tuple[Path, ...] = ()) -> tuple[dict, Path]:
    """The raw mapping of a vessel file with its ``base:`` chain resolved, and its path.

    A variant file holds ``base: <vessel name or path>``, optionally ``replace: [section, ...]``, and the keys
    that differ from the base (merged over it by ``merge_over``).
    """
    path = resolve_vessel_path(name_or_path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of vessel keys at the top level, got {type(data).__name__}")
    if "base" not in data:
        if "replace" in data:
            raise ConfigError(f"{path}: key 'replace': only a variant (a file with 'base:') replaces sections")
        return data, path
    base, replace = data["base"], data.get("replace", [])
    if not isinstance(base, str):
        raise ConfigError(f"{path}: key 'base': expected the name or path of the vessel this one varies, got {base!r}")
    if not (isinstance(replace, list) and all(isinstance(k, str) for k in replace)):
        raise ConfigError(f"{path}: key 'replace': expected a list of top-level section names, got {replace!r}")
    if path in _seen:
        raise ConfigError(f"{path}: key 'base': the chain of base vessels returns to this file")
    try:
        base_data, _ = vessel_data(base, _seen + (path,))
    except ConfigError as exc:
        raise ConfigError(f"{path}: key 'base': {exc}") from None
    unknown = [k for k in replace if k not in data]
    if unknown:
        raise ConfigError(f"{path}: key 'replace': {unknown} named but not given in this file")
    variant = {k: v for k, v in data.items() if k not in ("base", "replace")}
    return merge_over(base_data, variant, lambda key, _: key in replace), path


def load_vessel_config(name_or_path: str | Path) -> VesselConfig:
    """Load and validate a vessel by name or path (a file with ``base: <vessel>`` holds only what differs)."""
    data, path = vessel_data(name_or_path)
    return parse_vessel(data, str(path))
