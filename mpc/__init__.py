"""CasADi NMPC track-keeper: prediction from ship/'s own force code, a disturbance observer, RTI with HPIPM.

Modules: config (validated configs/mpc/*.yaml), prediction (the smooth prediction configuration of the ship
model), shooting (the generated, compiled multiple-shooting function with sensitivities), qp (the
Gauss-Newton QP of one real-time iteration, HPIPM), nlp (the same problem for IPOPT: cold start and the
robust alternative), observer (extended Kalman filter on the measured states with current and bias),
controller (one ship's MPC: observer, solve, fallback, counters), record (the per-sample record: solver path and
status, KKT residual, cost, slacks, the plan's torque, load and power over the horizon, solve time). Its solve-time bench steers through the agents
interface, so it is agents.mpc_bench (``python -m agents.mpc_bench --json``).

Importing ``mpc`` loads only this docstring: the submodules (and CasADi's solvers) load when used.
"""
