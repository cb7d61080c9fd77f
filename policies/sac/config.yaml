env:
  config: trackkeeping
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
n_envs: 64
timesteps: 8000000
wall_limit_s: 4500.0
seed: 0
torch_threads: 1
description: SAC 128x128, 64 ships, unconstrained
policy:
  net_arch:
  - 128
  - 128
  activation: relu
  log_std_init: 0.0
normalize:
  observations: true
  rewards: true
  clip_obs: 10.0
  clip_reward: 10.0
shield:
  enabled: false
  margin: 0.05
evaluation:
  episodes: 32
  first_seed: 900000
  every_steps: 250000
  settle_s: 60.0
algorithm: sac
hyperparameters:
  learning_rate: 0.0003
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  tau: 0.005
  gamma: 0.998
  train_freq: 1
  gradient_steps: 4
  ent_coef: auto
