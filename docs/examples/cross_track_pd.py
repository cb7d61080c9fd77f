"""A user's controller in the benchmark (issue 20): a PD rudder on the ship's and the gear's cross-track error.

    # my_pd.yaml (anywhere; evaluate.py imports cross_track_pd from the working directory or PYTHONPATH)
    controller: cross_track_pd:CrossTrackPD
    params: {kp: 0.01, kg: 3.0, kd: 2.0}

    PYTHONPATH=docs/examples python evaluate.py --controllers my_pd.yaml,autopilot --suite smoke --out results/pd
"""
import numpy as np

from agents.base import Controller


class CrossTrackPD(Controller):
    """rudder / rudder max = -(kp (e + kg e_gear) + kd psi_e), with e and e_gear the ship's and the gear's
    cross-track errors (m, > 0 to starboard) and psi_e the heading error (rad); rpm at the middle of its range
    (88 rpm), thruster off. Batched: one row per ship."""

    def __init__(self, context, params=None, source="<dict>"):
        super().__init__(context, params, source)
        params = dict(params or {})
        self.kp, self.kg, self.kd = (float(params.get(k, d)) for k, d in (("kp", 0.01), ("kg", 3.0), ("kd", 2.0)))

    def reset(self, n, seeds=None):
        self._check_reset(n, seeds)

    def act(self, obs, info):
        seen = self.context.decode(self._check_obs(obs))  # SI values by observation name (envs.observations)
        error = self.kp * (seen["cross_track"] + self.kg * seen["gear_cross_track"]) + self.kd * seen["heading_error"]
        actions = np.zeros((self.n, self.context.act_dim), dtype=np.float32)
        actions[:, 0] = np.clip(-error, -1.0, 1.0)
        return actions
