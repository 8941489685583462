# DQN on the departure benchmark under realistic limits (the benchmark's algorithms: PPO and SAC continuous, DQN discrete).
# Reproduce: maxaccel train --config configs/train/departure_dqn_realistic.yaml --seed S
env_id: maxaccel/IntersectionDeparture-v0
env_kwargs:
  config: {acceleration_limits: realistic, action_type: discrete, grade_pct: [-4.0, 8.0],
           ego_category: {V1: 0.4, V2: 0.3, V3: 0.3}, ego_load_kg: random}
algo: dqn
policy: MlpPolicy
total_timesteps: 100000
n_envs: 1
vec_env: dummy
hyperparams: {learning_rate: 5.0e-4, buffer_size: 50000, batch_size: 64, learning_starts: 1000, target_update_interval: 1000, train_freq: 4, exploration_fraction: 0.3, exploration_final_eps: 0.05, policy_kwargs: {net_arch: [64, 64]}}
eval: {freq_steps: 20000, episodes: 20}
checkpoint_freq_steps: 20000
seed: 0
