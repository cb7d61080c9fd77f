# The resolved training config of this run (every key, defaults filled in).
# timesteps below (10,000,000) is the total requested; the run has made 9,134,336 env-steps: stopped by the wall limit (wall_limit_s).
# summary.json has both (timesteps, timesteps_requested); train.py --resume runs/res_lag continues it.
env:
  config: null
  overrides: {}
  mixture:
  - config: trackkeeping
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
    ships: 16
  - config: trackkeeping
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
      name: trackkeeping_long_haul_090
      track:
        kind: straight
        length_m: 2500
        course_deg: 90
    ships: 8
  - config: trackkeeping
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
      name: trackkeeping_heavy_gear
      vessel: trawler_heavy_gear
    ships: 8
  - config: trackkeeping
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
      name: trackkeeping_mmg_rudder
      vessel: trawler_mmg_rudder
    ships: 8
  - config: trackkeeping_haul_turn
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
    ships: 4
  - config: trackkeeping_haul_turn
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
      name: trackkeeping_haul_turn_port
      track:
        kind: haul_turn
        leg_m: 600
        spacing_m: 2000
        turn: port
        arc_segments: 36
    ships: 4
  - config: trackkeeping_dogleg_port
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
    ships: 8
  - config: trackkeeping_dogleg_starboard
    overrides:
      reward:
        cross_track_scale_m: 30
        weights:
          corridor_exit: 300
          finish: 50
      weather:
        weights:
        - 1
        - 1
        - 2
        - 2
    ships: 8
n_envs: 64
timesteps: 10000000
wall_limit_s: 2700.0
seed: 0
torch_threads: 1
description: PPO-Lagrangian (PID, a multiplier per BF), residual on the autopilot,
  on the haul mixture
policy:
  net_arch:
  - 64
  - 64
  activation: tanh
  log_std_init: -1.0
  mirror_symmetric: true
  residual:
    controller: autopilot
    scale: 0.5
normalize:
  observations: true
  rewards: true
  clip_obs: 10.0
  clip_reward: 10.0
shield:
  enabled: false
  margin: 0.05
evaluation:
  episodes: 40
  first_seed: 900000
  every_steps: 1000000
  settle_s: 60.0
  target_success: 0.98
checkpoint:
  every_steps: 500000
  replay_buffer: true
callbacks: []
algorithm: ppo
hyperparameters:
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  gamma: 0.998
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
constraint:
  method: pid_lagrangian
  per: beaufort
  cost_limit: 2.0
  lambda_init: 0.5
  lambda_lr: 0.01
  kp: 0.05
  ki: 0.05
  kd: 0.0
  integral_clip: 2.0
  ema: 0.5
  lambda_max: 100.0
  cost_gamma: 0.99
  cost_gae_lambda: 0.95
  cost_vf_lr: 0.001
  cost_vf_epochs: 5
