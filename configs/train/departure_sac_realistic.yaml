# SAC on the departure benchmark under realistic limits (the benchmark's algorithms: PPO and SAC continuous, DQN discrete).
# Reproduce: maxaccel train --config configs/train/departure_sac_realistic.yaml --seed S
env_id: maxaccel/IntersectionDeparture-v0
env_kwargs:
  config: {acceleration_limits: realistic, action_type: continuous, grade_pct: [-4.0, 8.0],
           ego_category: {V1: 0.4, V2: 0.3, V3: 0.3}, ego_load_kg: random}
algo: sac
policy: MlpPolicy
total_timesteps: 100000
n_envs: 1
vec_env: dummy
hyperparams: {learning_rate: 3.0e-4, buffer_size: 100000, batch_size: 256, learning_starts: 1000, policy_kwargs: {net_arch: [64, 64]}}
eval: {freq_steps: 20000, episodes: 20}
checkpoint_freq_steps: 20000
seed: 0
