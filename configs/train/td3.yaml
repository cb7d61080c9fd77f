# TD3, unconstrained (as SAC: 16 ships, 2 gradient steps per vector step). python train.py --config td3 --out runs/td3
algorithm: td3
description: TD3 128x128, 16 ships, unconstrained
# Training reward shaping (the benchmark scores the metrics, not the reward): the cross-track term at 1/30 m
# instead of 1/157 m (x weight 0.5: 5 m off costs 0.083 a step, so holding within metres pays), and the corridor
# exit at 300 so that a far-off ship never prefers to leave (at the 157 m edge the term is -2.6 a step), the finish
# at 50 (25 m off at the last waypoint costs 50: without it the policies let the line go over the last minutes and
# missed success in BF 9), and BF 8-9 drawn twice as often as BF 6-7 (where the policies lose the line).
env: {config: trackkeeping, overrides: {reward: {cross_track_scale_m: 30, weights: {corridor_exit: 300, finish: 50}},
                                        weather: {weights: [1, 1, 2, 2]}}}
n_envs: 16
timesteps: 3000000
wall_limit_s: 1200           # the 20-minute training budget: stops there (summary.json: stopped_by_wall_limit, steps)
seed: 0
torch_threads: 1
policy: {net_arch: [128, 128], activation: relu}
# gamma 0.998 (issue 17): the gear answers a move of the ship over about 350 s; 0.99 sees 100 s ahead, too short to
# credit a steering action with the gear's answer (retrained with 0.99: 65 m RMS, 6 % success at 2 M steps)
hyperparameters: {learning_rate: 1.0e-3, buffer_size: 1000000, learning_starts: 10000, batch_size: 256, tau: 0.005,
                  gamma: 0.998, train_freq: 1, gradient_steps: 2, policy_delay: 2, target_policy_noise: 0.2,
                  target_noise_clip: 0.5, action_noise_std: 0.1}
normalize: {observations: true, rewards: true}
evaluation: {episodes: 32, first_seed: 900000, every_steps: 100000, settle_s: 60}
