# ppo_lagrangian_residual on four times the ships with a quarter of the rollout and fewer epochs (issue 19 item 4):
# 256 ships (each entry 4x its ships in ppo_lagrangian_residual), n_steps 64 (the same 16,384 samples a rollout),
# 4 epochs of 2 minibatches of 8,192 instead of 10 of 4: one env step advances 256 ships (its Python bookkeeping
# and the policy's forward pass shared by 4x the ships) and an update costs 2.5x less.
# python train.py --config ppo_lagrangian_residual_fast --out runs/ppo_lagrangian_residual_fast
algorithm: ppo
description: PPO-Lagrangian (PID, a multiplier per BF), residual on the autopilot, on the haul mixture, 256 ships
# Every entry takes the reward shaping and the BF weights of ppo_lagrangian.yaml (the anchor below; the comments
# there say why), BF 6-9 drawn per episode, wind from U[0, 360) deg and the waves +-30 deg off it, the current from
# U[0, 360): weather from port and from starboard alike on every track (envs/weather.py, configs/envs/*.yaml).
# The ships: 64 + 32 on straight lines, 32 + 32 on the variants, 16 + 16 in haul turns (2,800 s episodes against 700-2,000 s
# on the straight line: the turns' share of the env-steps is their share of the ships), 32 + 32 on the dog-legs.
env:
  mixture:
    - config: trackkeeping                   # the 1,500 m line on 000, the nominal trawler (500 m of warp, 40 t)
      overrides: &shaping
        reward: {cross_track_scale_m: 30, weights: {corridor_exit: 300, finish: 50}}
        weather: {weights: [1, 1, 2, 2]}
      ships: 64
    - config: trackkeeping                   # a longer haul on another course: 2,500 m on 090
      overrides: {<<: *shaping, name: trackkeeping_long_haul_090, track: {kind: straight, length_m: 2500, course_deg: 90}}
      ships: 32
    - config: trackkeeping                   # gear randomisation: 48 t pull at 3 kn and 10 t more gear mass
      overrides: {<<: *shaping, name: trackkeeping_heavy_gear, vessel: trawler_heavy_gear}
      ships: 32
    - config: trackkeeping                   # rudder randomisation: the MMG 2015 rudder model instead of Inoue 1981
      overrides: {<<: *shaping, name: trackkeeping_mmg_rudder, vessel: trawler_mmg_rudder}
      ships: 32
    - config: trackkeeping_haul_turn         # 600 m, the 180 deg turn of 1,000 m radius to starboard, 600 m back
      overrides: *shaping
      ships: 16
    - config: trackkeeping_haul_turn         # the same to port
      overrides: {<<: *shaping, name: trackkeeping_haul_turn_port,
                  track: {kind: haul_turn, leg_m: 600, spacing_m: 2000, turn: port, arc_segments: 36}}
      ships: 16
    - config: trackkeeping_dogleg_port       # 900 m, 60 deg to port, 700 m
      overrides: *shaping
      ships: 32
    - config: trackkeeping_dogleg_starboard  # 900 m, 60 deg to starboard, 700 m
      overrides: *shaping
      ships: 32
# n_envs: the entries' ships, 256 (the default for a mixture; a different value is refused)
timesteps: 10000000
seed: 0
torch_threads: 1
policy: {net_arch: [64, 64], activation: tanh, log_std_init: -1.0, mirror_symmetric: true,
         residual: {controller: autopilot, scale: 0.5}}
hyperparameters: {learning_rate: 3.0e-4, n_steps: 64, batch_size: 8192, n_epochs: 4, gamma: 0.998, gae_lambda: 0.95,
                  clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
normalize: {observations: true, rewards: true}
# The integral's error clipped to +-2 s (the cost limit): unclipped (ki 0.005, as ppo_lagrangian.yaml) the first
# rollouts' ~600 s an episode over rated wound lambda up to 20-22 and a cost of 0 unwound it by 0.01 a rollout, so it
# stayed there for the rest of a 10 M-step run (docs/training.md); clipped, lambda's integral part moves by at most
# ki x 2 = 0.1 a rollout either way and the P term (0.05 per s of excess) answers a large violation at once.
constraint: {method: pid_lagrangian, per: beaufort, cost_limit: 2.0, lambda_init: 0.5, kp: 0.05, ki: 0.05, kd: 0.0, ema: 0.5,
             integral_clip: 2.0, lambda_max: 100.0, cost_gamma: 0.99, cost_gae_lambda: 0.95, cost_vf_lr: 1.0e-3, cost_vf_epochs: 5}
# 40 validation episodes (seeds 900000-900039), each entry its share by ships: 9, 5, 5, 5, 3, 3, 5, 5
evaluation: {episodes: 40, first_seed: 900000, every_steps: 1000000, settle_s: 60}
