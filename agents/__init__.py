"""Controllers behind one interface (agents.base), their registry (agents.registry) and the benchmark runner.

    import agents
    agents.available_controllers()            # ['autopilot', 'autopilot_rudder_only', ..., 'mpc', 'zero']
    ctx = agents.ControllerContext.from_env(env)
    ctl = agents.make("autopilot", ctx); ctl.reset(n, seeds); actions = ctl.act(obs, agents.instrument_info(info))
    pilot = agents.controller_for(env, "mpc"); action = pilot.predict(obs, info)   # one gym.make env (single_ship)
    policy = agents.load_policy("policies/ppo_shield")                              # a policy with its shield
    agents.register_controller("mypd", "mypd:CrossTrackPD")                        # a user's controller kind

Importing this package loads neither torch nor the MPC's solver: controllers are string entry points
(agents.registry.KINDS) imported when one is built. Modules: base (interface, context, instrument info),
registry (shipped kinds, user entry points, policy folders), single_ship (``predict(obs, info)`` in a plain
Gymnasium loop), baselines (zero action), guidance (LOS), autopilot; the benchmark: suite (suite files), runner
(stepping and recording), metrics (defined once), stats (stratified bootstrap), results (aggregates, files,
table), plots, benchmark (the evaluate.py command line); mpc_bench (the MPC's solve time, ``python -m
agents.mpc_bench --json``).
"""
from __future__ import annotations

from .base import INSTRUMENT_KEYS, Controller, ControllerContext, instrument_info, reset_instruments
from .registry import KINDS, available_controllers, default_controllers, is_learned, load_spec, make, register_controller
from .single_ship import SingleShip, controller_for, load_policy

__all__ = ["INSTRUMENT_KEYS", "KINDS", "Controller", "ControllerContext", "SingleShip", "available_controllers",
           "controller_for", "default_controllers", "instrument_info", "is_learned", "load_policy", "load_spec", "make",
           "register_controller", "reset_instruments"]
