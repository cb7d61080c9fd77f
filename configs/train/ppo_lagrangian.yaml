# PPO-Lagrangian (PID multiplier, Stooke et al. 2020) on the episode cost: at most 2 s over rated shaft torque per
# episode (0.2-0.6 % of a 350-1000 s episode). python train.py --config ppo_lagrangian --out runs/ppo_lagrangian
algorithm: ppo
description: PPO-Lagrangian (PID), cost limit 2 s over rated torque per episode
# Training reward shaping (the benchmark scores the metrics, not the reward): the cross-track term at 1/30 m
# instead of 1/157 m (x weight 0.5: 5 m off costs 0.083 a step, so holding within metres pays), and the corridor
# exit at 300 so that a far-off ship never prefers to leave (at the 157 m edge the term is -2.6 a step), the finish
# at 50 (25 m off at the last waypoint costs 50: without it the policies let the line go over the last minutes and
# missed success in BF 9), and BF 8-9 drawn twice as often as BF 6-7 (where the policies lose the line).
env: {config: trackkeeping, overrides: {reward: {cross_track_scale_m: 30, weights: {corridor_exit: 300, finish: 50}},
                                        weather: {weights: [1, 1, 2, 2]}}}
n_envs: 64
timesteps: 10000000
seed: 0
torch_threads: 1
policy: {net_arch: [64, 64], activation: tanh, log_std_init: -0.5}
# gamma 0.998 (issue 17): the gear answers a move of the ship over about 350 s; 0.99 sees 100 s ahead, too short to
# credit a steering action with the gear's answer (retrained with 0.99: 65 m RMS, 6 % success at 2 M steps)
hyperparameters: {learning_rate: 3.0e-4, n_steps: 256, batch_size: 4096, n_epochs: 10, gamma: 0.998, gae_lambda: 0.95,
                  clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
normalize: {observations: true, rewards: true}
constraint: {method: pid_lagrangian, cost_limit: 2.0, lambda_init: 0.5, kp: 0.05, ki: 0.005, kd: 0.0, ema: 0.5,
             lambda_max: 100.0, cost_gamma: 0.99, cost_gae_lambda: 0.95, cost_vf_lr: 1.0e-3, cost_vf_epochs: 5}
evaluation: {episodes: 32, first_seed: 900000, every_steps: 500000, settle_s: 60}
