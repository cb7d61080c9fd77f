"""The validation suite: the trawler targets of paper 004 (T1-T3), KVLCC2 against the MMG standard,
and the IMO MSC.137(76) criteria, as a table (printed, Markdown, JSON) and plots in an output folder.

    python evaluate.py --out results        (the project's main job, for now)
    python -m ship.studies.validation --out results
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from .. import bemt, units
from ..bseries import b_series
from ..config import load_vessel_config, parse_vessel, read_yaml, resolve_vessel_path
from ..model import ModelOptions, ShipModel, load_model
from ..selfprop import self_propulsion
from ..simulator import Simulator
from ..xp import numpy_ops
from . import mmg_reference as ref
from . import paper_runs as pr
from . import plots
from .bemt_chart import plot_chart
from .capability import Controls, study
from .capability_plots import plot_polar
from .imo import criteria
from .manoeuvre import turning, zigzag


@dataclass
class Row:
    target: str
    finding: str
    paper: str
    ours: str
    band: str
    passed: bool | None
    note: str = ""


@dataclass
class Report:
    rows: list[Row] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)
    figures: list[str] = field(default_factory=list)


def _fmt(x, digits=3) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def _variant(name: str, **changes) -> ShipModel:
    """A shipped vessel with some config sections changed (e.g. the paper's trawl pull form)."""
    data = read_yaml(resolve_vessel_path(name))
    for dotted, value in changes.items():
        node = data
        *path, last = dotted.split(".")
        for key in path:
            node = node[key]
        node[last] = value
    return ShipModel(parse_vessel(data, f"{name} variant"))


def trawler_rows(rep: Report, out: Path, progress) -> None:
    model = load_model("trawler")
    sim = Simulator(model)
    sp = self_propulsion(model, 88.0)
    rep.data["T1"] = sp.as_dict()
    rep.rows.append(Row("T1", "88 rpm holds 3 kn with the 40 t pull", "3.00 kn", f"{sp.speed_kn:.3f} kn (t = {sp.thrust_deduction:.4f} derived)",
                        "3.00 +/- 0.02 kn", abs(sp.speed_kn - 3.0) <= 0.02,
                        f"Q = {sp.torque_kNm:.0f} kNm at the trawling point"))
    progress.update()

    paper_form = _variant("trawler", **{"trawl.model": "constant_pull"})
    turns, hists = {}, {}
    for label, m, s in (("towed gear", model, sim), ("paper pull", paper_form, Simulator(paper_form))):
        for side in ("starboard", "port"):
            res, hist = turning(m, 35.0, side, sim=s, duration=None if label == "towed gear" else 900.0)
            turns[(label, side)], hists[f"{label}, {side}"] = res, hist
    rep.data["T2"] = {f"{k[0]}/{k[1]}": v for k, v in turns.items()}
    for label in ("towed gear", "paper pull"):
        st, po = turns[(label, "starboard")], turns[(label, "port")]
        complete = all(r["heading_change_deg"] >= 360 for r in (st, po))
        diffs = [abs(st[k] - po[k]) / max(abs(st[k]), abs(po[k])) for k in ("advance_L", "transfer_L", "tactical_diameter_L")
                 if st[k] is not None and po[k] is not None]
        within = bool(diffs) and max(diffs) <= 0.10
        ours = (f"stbd A {_fmt(st['advance_L'])} Tr {_fmt(st['transfer_L'])} TD {_fmt(st['tactical_diameter_L'])} L; "
                f"port A {_fmt(po['advance_L'])} Tr {_fmt(po['transfer_L'])} TD {_fmt(po['tactical_diameter_L'])} L; "
                f"max port/stbd diff {max(diffs) * 100:.0f} %" if diffs else "no 90 deg heading change")
        note = ("trawl " + label + ": " + ("turns complete; " if complete else "turn incomplete; ")
                + ("" if within else "the port/stbd gap comes from K_2 = 1.065/0.935 (paper eq 9) at slip 0.87, where the "
                   "slipstream term is ~95 % of V_R^2; with K_2 equal both sides the turns are mirror images (tested)"))
        rep.rows.append(Row("T2", f"35 deg turn both ways, 3 kn, 40 t ({label})", "turning satisfactory (Fig 7)", ours,
                            "completes both ways; port/stbd within 10 %", complete and within, note))
    plots.plot_turning_comparison({k: v for k, v in hists.items()}, model.lpp, model.beam, out / "trawler_turning_35.png",
                                  "Trawler, 35 deg rudder, 3 kn, 88 rpm, 40 t pull")
    plots.plot_manoeuvre(hists["towed gear, starboard"], model.lpp, model.beam, out / "trawler_turning_35_starboard.png",
                         "Trawler 35 deg starboard turn (towed-gear trawl)")
    rep.figures += ["trawler_turning_35.png", "trawler_turning_35_starboard.png"]
    progress.update()

    t3, t3h = {}, {}
    for label, m in (("towed gear", model), ("paper pull", paper_form)):
        for thrust in (50.0, 100.0):
            res, hist = turning(m, 0.0, "starboard", duration=240.0, thruster_deg=90.0, thrust_kN=thrust)
            t3[(label, thrust)], t3h[f"{label}, {thrust:g} kN"] = res, hist
    rep.data["T3"] = {f"{k[0]}/{k[1]:g}kN": v for k, v in t3.items()}
    for label in ("towed gear", "paper pull"):
        a, b = t3[(label, 50.0)], t3[(label, 100.0)]
        ok = 0 < a["heading_change_deg"] < b["heading_change_deg"] and a["yaw_rate_end_deg_s"] > 0
        rep.rows.append(Row("T3", f"thruster alone (90 deg) turns the ship ({label})", "100 kN faster than 50 kN (Fig 8)",
                            f"r(240 s) {a['yaw_rate_end_deg_s']:.3f} / {b['yaw_rate_end_deg_s']:.3f} deg/s; "
                            f"heading change {a['heading_change_deg']:.1f} / {b['heading_change_deg']:.1f} deg",
                            "turns; monotone in thrust", ok,
                            "the stern towing point's restoring moment holds the heading change to ~10 deg" if label == "towed gear" else ""))
    plots.plot_turning_comparison(t3h, model.lpp, model.beam, out / "trawler_thruster_turning.png",
                                  "Trawler, rudder 0, azimuth thruster at 90 deg, 240 s")
    rep.figures.append("trawler_thruster_turning.png")
    progress.update()


def weather_rows(rep: Report, out: Path, progress) -> None:
    """T4-T10 (paper 004 sections 5-7) on the paper presets, the K_2 sensitivity, and the capability polar."""
    wr = pr.t4_t5_wind_rudder(out)
    thr = pr.t6_t7_thruster(out)
    progress.update()
    waves = pr.t8_waves(out)
    comb = pr.t9_combined(out)
    models = pr.t10_wind_models(out)
    progress.update()
    variant = pr.slipstream_variant(0.25)
    wr_v, thr_v, comb_v = pr.t4_t5_wind_rudder(None, variant), pr.t6_t7_thruster(None, variant), pr.t9_combined(None, variant)
    mmg = pr.mmg_rudder_variant()
    wr_m, comb_m = pr.t4_t5_wind_rudder(None, mmg), pr.t9_combined(None, mmg)
    cubic = pr.cubic_hull_variant()
    wr_c, thr_c = pr.t4_t5_wind_rudder(None, cubic), pr.t6_t7_thruster(None, cubic)
    rep.data["sensitivity_cubic_hull"] = {"T4_T5": wr_c, "T6_T7": thr_c}
    rep.data.update(T4_T5=wr, T6_T7=thr, T8=waves, T9=comb, T10=models,
                    sensitivity_k2_0p25={"T4_T5": wr_v, "T6_T7": thr_v, "T9": comb_v},
                    sensitivity_mmg_rudder={"T4_T5": wr_m, "T9": comb_m})
    progress.update()
    r0, keeper = wr["rudder 0"], wr["rudder <= 35 keeper"]
    rep.rows.append(Row("T4", "BF 9 beam wind, 88 rpm: rudder cannot hold the heading", "heading lost (Fig 12 left)",
                        f"rudder 0: {r0['heading_dev_180_deg']:+.1f} deg at 180 s (bow into the wind; "
                        f"{wr_c['rudder 0']['heading_dev_180_deg']:+.1f} with the published cubic hull); 35 deg fixed: spins; "
                        f"heading keeper <= 35 deg: held, max {keeper['max_heading_dev_deg']:.1f} deg",
                        "report; say why if held", not keeper["held"],
                        "the model holds where the paper loses it: at slip 0.87 the Inoue slipstream term is ~95 % of V_R^2, "
                        f"so the rudder is strong; with K_2 = 0.25 the keeper still holds (max {wr_v['rudder <= 35 keeper']['max_heading_dev_deg']:.1f} deg); "
                        f"the MMG 2015 rudder (momentum-theory slipstream) holds too (max {wr_m['rudder <= 35 keeper']['max_heading_dev_deg']:.1f} deg)"))
    h = wr["100 rpm"]
    rep.rows.append(Row("T5", "same at 100 rpm: heading held, speed rises", "held, ~6 kn (Fig 12 right)",
                        f"held (max {h['max_heading_dev_deg']:.1f} deg); {h['speed_kn_180']:.2f} kn at 180 s; "
                        f"Q/Q_rated max {h['torque_over_rated_max']:.2f}", "held; 4.5-8 kn; Q/Q_rated > 1",
                        h["held"] and 4.5 <= h["speed_kn_180"] <= 8 and h["torque_over_rated_max"] > 1, "Q_rated 382 kNm (assumed engine)"))
    t6 = thr["T6"]["min_holding_thrust_kN"]
    rep.rows.append(Row("T6", "BF 9 beam wind: thrust to hold (thruster 90 deg, rudder 0)", "120-150 kN (Fig 13)",
                        f"{_fmt(t6, 4)} kN", "80-220 kN", t6 is not None and 80 <= t6 <= 220,
                        f"K_2 = 0.25: {_fmt(thr_v['T6']['min_holding_thrust_kN'], 4)} kN; published cubic hull: "
                        f"{_fmt(thr_c['T6']['min_holding_thrust_kN'], 4) + ' kN' if thr_c['T6']['min_holding_thrust_kN'] else 'not held up to 262 kN'}"))
    t7 = thr["T7"]["min_holding_thrust_kN"]
    rep.rows.append(Row("T7", "3 kn beam current: thrust to hold", "100-120 kN (Fig 15)", f"{_fmt(t7, 4)} kN" if t7 else "not held up to 262 kN",
                        "60-180 kN", t7 is not None and 60 <= t7 <= 180,
                        "current as a load (the paper's eq 19): the ship drifts through the water at ~1 m/s and the hull's "
                        "sway-yaw coupling (N'_v, bow-heavy cross-flow) yaws it; with the current in the relative velocity "
                        f"(our default) it needs {_fmt(thr['T7_relative_velocity']['min_holding_thrust_kN'], 3)} kN "
                        f"(heading change without thrust {thr['T7_relative_velocity']['max_heading_dev_deg_no_thrust']:.1f} deg)"))
    rep.rows.append(Row("T8", "BF 9 beam waves: held without thruster, large sway; less with 50 kN at 60 deg", "held; sway limited (Fig 16)",
                        f"held {waves['held_without']}; sway {waves['sway_without_m']:.0f} m -> {waves['sway_with_m']:.0f} m with thruster",
                        "held; smaller sway with thruster", waves["held_without"] and abs(waves["sway_with_m"]) < abs(waves["sway_without_m"]),
                        "rudder as a heading keeper (<= 35 deg)"))
    cases = ", ".join(f"BF{c['bf']} {_fmt(c['min_holding_thrust_kN'], 3)}" for c in comb["cases"])
    cases_v = ", ".join(f"BF{c['bf']} {_fmt(c['min_holding_thrust_kN'], 3)}" for c in comb_v["cases"])
    rep.rows.append(Row("T9", "wind+waves+current, 175 kN, rudder 35, thruster 60: max BF", "BF 8 (Fig 17)",
                        f"BF {comb['max_bf_held']} (thrust kN: {cases})", "BF 8", comb["max_bf_held"] == 8,
                        f"the rudder alone holds BF 9 (so does the MMG 2015 rudder: BF {comb_m['max_bf_held']}); "
                        f"K_2 = 0.25 gives BF {comb_v['max_bf_held']} ({cases_v})"))
    sw = models["sway_m"]
    rep.rows.append(Row("T10", "three wind models give similar behaviour", "similar (Fig 9)",
                        ", ".join(f"{k} {v:.0f} m" for k, v in sw.items()) + f"; spread {models['spread'] * 100:.0f} %",
                        "sway at 180 s within 25 %", models["spread"] <= 0.25, "BF 9 beam wind, rudder 0, no thruster"))
    rep.figures += ["paper_bf9_wind_rudder.png", "paper_thruster_wind_current.png", "paper_bf9_waves.png",
                    "paper_combined_required_thrust.png", "paper_bf9_wind_models.png"]
    polar = study("trawler", [6, 7, 8, 9], ["wind", "waves", "current"], [float(d) for d in range(0, 360, 15)],
                  Controls(0.0, 90.0), paper=False)
    rep.data["capability_polar"] = polar
    plot_polar(polar, out / "capability_polar.png")
    rep.figures.append("capability_polar.png")
    progress.update()


def plant_rows(rep: Report, out: Path, progress) -> None:
    """Shaft loads in manoeuvres (targets S1-S4) and the torque trade-off of physics.md section 4."""
    trawler = load_model("trawler")
    res, hist = turning(trawler, 35.0, "starboard", duration=600.0)
    rep.data["S1"] = res
    rep.rows.append(Row("S1", "trawler 35 deg turn at constant rpm: torque rises", "Q/Q0 rises (000, 001 Fig 6)",
                        f"Q/Q0 max {res['torque_ratio_max']:.3f}; Q/Q_rated max {res['shaft_torque_over_rated_max']:.3f}; "
                        f"{res['overload_time_s']:.0f} s above rated", "Q/Q0 > 1, reported over time", res["torque_ratio_max"] > 1,
                        "governor (PI) holds 88 rpm; time history in trawler_turning_torque.png"))
    plots.plot_manoeuvre(hist, trawler.lpp, trawler.beam, out / "trawler_turning_torque.png", "Trawler 35 deg turn: shaft torque Q/Q0")
    q88 = self_propulsion(trawler, 88.0).torque_kNm * 1e3
    _, q100, _ = trawler.propeller.thrust_and_torque(numpy_ops, np.array([0.0]), np.array([100 / 60]))
    rated = trawler.engine.rated_torque
    rep.rows.append(Row("P4", "88 rpm at 3 kn within rated torque; 100 rpm at low speed above it", "physics.md s4: 88 % / 124 %",
                        f"{q88 / rated * 100:.1f} % / {q100[0] / rated * 100:.1f} %", "< 100 % / > 100 %",
                        q88 < rated < q100[0], "Q_rated 382 kNm (assumed 4000 kW at 100 rpm)"))
    modes = {}
    for mode in ("constant_rpm", "constant_torque", "constant_power"):
        m = load_model("trawler", ModelOptions(engine_mode=mode))
        r, h = turning(m, 35.0, "starboard", duration=300.0)
        modes[mode] = {"rpm_end": float(h["rpm"][-1]), "torque_ratio_end": float(h["torque_ratio"][-1]),
                       "power_ratio_end": float(h["prop_torque"][-1] * h["n"][-1] / (h["prop_torque"][0] * h["n"][0]))}
    rep.data["prime_mover_modes"] = modes
    rep.rows.append(Row("P0", "prime-mover modes in a 35 deg turn (paper 000)", "rpm, torque or power held",
                        "; ".join(f"{k}: rpm {v['rpm_end']:.1f}, Q/Q0 {v['torque_ratio_end']:.3f}, P/P0 {v['power_ratio_end']:.3f}"
                                  for k, v in modes.items()), "the named quantity held", 
                        abs(modes["constant_rpm"]["rpm_end"] - 88) < 0.5 and abs(modes["constant_torque"]["torque_ratio_end"] - 1) < 0.01
                        and abs(modes["constant_power"]["power_ratio_end"] - 1) < 0.01, "at 300 s"))
    progress.update()
    twin = load_model("twin_screw_a")
    tw, th = turning(twin, 35.0, "starboard")
    rep.data["S2"] = tw
    rep.rows.append(Row("S2", "twin screw, 35 deg turn, asymmetric wake (Table 3, Fn 0.23): outer shaft more loaded",
                        "outer up to +90 %, inner +30-50 % (full scale)",
                        f"outer Q/Q0 {tw['torque_ratio_outer']:.2f}, inner {tw['torque_ratio_inner']:.2f}; TD {tw['tactical_diameter_L']:.2f} L, "
                        f"U/U0 {tw['speed_ratio']:.2f}, r' {tw['yaw_rate_nd']:.2f}", "outer > inner in the steady turn",
                        tw["torque_ratio_outer"] > tw["torque_ratio_inner"],
                        "paper 000 Table 2: TD 3.455 L, U/U0 0.71, r' 0.583; our larger speed loss (regression hull, assumed "
                        "particulars) raises both ratios"))
    _plot_shafts(th, out / "twin_screw_shaft_torques.png")
    rep.figures += ["trawler_turning_torque.png", "twin_screw_shaft_torques.png"]
    progress.update()
    geometry = bemt.blade_geometry_from_config(trawler.cfg.propeller)
    bm = bemt.tune(geometry)
    chart = bemt.build_chart(bm)
    plot_chart(chart, out / "bemt_chart.png")
    rep.figures.append("bemt_chart.png")
    err = bm.fit
    rep.data["S3"] = {"beta0_max_rel_error_KT": err["max_rel_error_KT"], "beta0_max_rel_error_KQ": err["max_rel_error_KQ"],
                      "monotone_in_beta": chart.monotone_in_beta()}
    rep.rows.append(Row("S3", "BEMT in oblique flow: beta = 0 vs B-series; smooth, monotone in beta", "K_T, K_Q rise with beta (000 eq 17)",
                        f"max error K_T {err['max_rel_error_KT'] * 100:.1f} %, K_Q {err['max_rel_error_KQ'] * 100:.1f} % (J 0.1-1.0); "
                        f"monotone {chart.monotone_in_beta()}", "within 5 %; monotone",
                        err["max_rel_error_KT"] <= 0.05 and err["max_rel_error_KQ"] <= 0.05 and chart.monotone_in_beta(), ""))
    s4 = {}
    for vessel in ("trawler", "twin_screw_a"):
        for on in (False, True):
            cfg = load_vessel_config(vessel)
            prop = cfg.propeller.model_copy(update={"side_force": cfg.propeller.side_force.model_copy(update={"enabled": on})})
            r, _ = turning(load_model(cfg.model_copy(update={"propeller": prop})), 35.0, "starboard")
            s4[(vessel, on)] = r["tactical_diameter_L"]
    rep.data["S4"] = {f"{v}/{'on' if on else 'off'}": td for (v, on), td in s4.items()}
    rep.rows.append(Row("S4", "propeller side force (Ribner) on vs off: change in tactical diameter", "ignoring it tightens the turn (001)",
                        "; ".join(f"{v}: {s4[(v, False)]:.3f} -> {s4[(v, True)]:.3f} L ({(s4[(v, True)] / s4[(v, False)] - 1) * 100:+.0f} %)"
                                  for v in ("trawler", "twin_screw_a")), "report; wider with it",
                        all(s4[(v, True)] > s4[(v, False)] for v in ("trawler", "twin_screw_a")), "k_s = k_a = 1 (assumed)"))
    progress.update()


def _plot_shafts(hist: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(hist["t"], hist["shaft_torque_1"] / hist["shaft_torque_1"][0], label="port shaft (outer, starboard turn)")
    ax.plot(hist["t"], hist["shaft_torque_2"] / hist["shaft_torque_2"][0], label="starboard shaft (inner)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("Q / Q0")
    ax.set_title("Twin screw (ship A model), 35 deg starboard turn, asymmetric wake")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def kvlcc2_rows(rep: Report, out: Path, progress) -> None:
    model = load_model("kvlcc2_l7")
    sim = Simulator(model)
    rep.data["kvlcc2_l7"] = {}
    hists = {}
    for side in ("starboard", "port"):
        ours, hist = turning(model, 35.0, side, sim=sim)
        hists[side] = hist
        theirs = ref.turning(side)
        rep.data["kvlcc2_l7"][f"turning_{side}"] = {"ours": ours, "reference": theirs}
        for key, tol in (("advance_L", 0.03), ("tactical_diameter_L", 0.03)):
            err = abs(ours[key] - theirs[key]) / theirs[key]
            rep.rows.append(Row("K-T", f"KVLCC2 L7 35 deg {side}: {key}", _fmt(theirs[key], 4) + " (ref MMG)",
                                _fmt(ours[key], 4), "within 3 %", err <= tol, f"{err * 100:.2f} %"))
    plots.plot_turning_comparison(hists, model.lpp, model.beam, out / "kvlcc2_l7_turning_35.png", "KVLCC2 L7, 35 deg turning")
    rep.figures.append("kvlcc2_l7_turning_35.png")
    progress.update()
    for angle in (10.0, 20.0):
        for first in ("starboard", "port"):
            ours, hist = zigzag(model, angle, first, sim=sim)
            theirs = ref.zigzag(angle, first)
            rep.data["kvlcc2_l7"][f"zigzag_{angle:g}_{first}"] = {"ours": ours, "reference": theirs}
            for key in ("overshoot1_deg", "overshoot2_deg"):
                err = abs(ours[key] - theirs[key])
                rep.rows.append(Row("K-Z", f"KVLCC2 L7 {angle:g}/{angle:g} {first} first: {key}",
                                    _fmt(theirs[key], 4) + " (ref MMG)", _fmt(ours[key], 4), "within 1.5 deg", err <= 1.5,
                                    f"{err:.2f} deg"))
            if first == "starboard":
                name = f"kvlcc2_l7_zigzag_{angle:g}.png"
                plots.plot_zigzag(hist, angle, out / name, f"KVLCC2 L7 {angle:g}/{angle:g} zig-zag")
                rep.figures.append(name)
            progress.update()


def imo_rows(rep: Report, out: Path, progress) -> None:
    for vessel in ("kvlcc2", "trawler"):
        model = load_model(vessel)
        sim = Simulator(model)
        speed = units.knots_to_ms(model.cfg.approach.speed_kn)
        turn, _ = turning(model, 35.0, "starboard", sim=sim)
        zz10, _ = zigzag(model, 10.0, "starboard", sim=sim)
        zz20, _ = zigzag(model, 20.0, "starboard", sim=sim)
        rows = criteria(model.lpp / speed, turn, zz10, zz20)
        rep.data[f"imo_{vessel}"] = rows
        for r in rows:
            rep.rows.append(Row("IMO", f"{vessel} at {model.cfg.approach.speed_kn:g} kn: {r['criterion']}", "-",
                                f"{_fmt(r['value'])} {r['unit']}", f"<= {r['limit']:g} {r['unit']}", r["passed"],
                                "sanity check (MSC.137(76))"))
        progress.update()


def chart_figure(out: Path, rep: Report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    J = np.linspace(0, 1.4, 141)
    kt, kq = b_series(J, 1.2, 0.611, 4)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(J, kt, label="K_T")
    ax.plot(J, 10 * kq, label="10 K_Q")
    ax.set_xlabel("J")
    ax.set_title("Trawler propeller, B-series Z4 P/D 1.2 AE/A0 0.611")
    ax.grid(True)
    ax.axhline(0, color="k", lw=0.5)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "propeller_b_series.png", dpi=110)
    plt.close(fig)
    rep.figures.append("propeller_b_series.png")


def markdown(rep: Report) -> str:
    head = "| # | finding | paper / reference | ours | band | pass | note |\n|---|---|---|---|---|---|---|\n"
    mark = {True: "yes", False: "**no**", None: "-"}
    return head + "".join(f"| {r.target} | {r.finding} | {r.paper} | {r.ours} | {r.band} | {mark[r.passed]} | {r.note} |\n" for r in rep.rows)


def run(out: Path) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    rep = Report()
    with tqdm(total=17, desc="validation", unit="case", file=sys.stderr) as progress:
        trawler_rows(rep, out, progress)
        weather_rows(rep, out, progress)
        plant_rows(rep, out, progress)
        kvlcc2_rows(rep, out, progress)
        imo_rows(rep, out, progress)
        chart_figure(out, rep)
    # serialise both before writing either, so a failure leaves no half-written result
    table = markdown(rep)
    data = json.dumps({"rows": [r.__dict__ for r in rep.rows], "data": rep.data, "figures": rep.figures}, indent=2,
                      default=_json_default)
    (out / "validation.md").write_text(table)
    (out / "validation.json").write_text(data)
    return rep


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(type(obj).__name__)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ship.studies.validation", description="Run the validation suite.")
    p.add_argument("--out", type=Path, required=True, help="output folder for the table (md, json) and plots (png)")
    args = p.parse_args(argv)
    rep = run(args.out)
    print(markdown(rep))
    failed = [r for r in rep.rows if r.passed is False]
    print(f"{len(rep.rows)} rows, {len(failed)} outside their band; table and {len(rep.figures)} plots in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
