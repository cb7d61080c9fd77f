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
wall_limit_s: 1500.0
seed: 0
torch_threads: 1
description: PPO 64x64, 64 ships, unconstrained (the shaft may overload)
policy:
  net_arch:
  - 64
  - 64
  activation: tanh
  log_std_init: -0.5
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
  every_steps: 500000
  settle_s: 60.0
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
constraint: null
