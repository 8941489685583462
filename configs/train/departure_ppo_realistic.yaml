# PPO on the intersection-departure benchmark, trained under realistic acceleration limits on the
# experiment's training distribution: grades −4 … +8 %, ego category V1/V2/V3, random load.
# Reproduce: maxaccel train --config configs/train/departure_ppo_realistic.yaml --seed S
env_id: maxaccel/IntersectionDeparture-v0
env_kwargs:
  config:
    acceleration_limits: realistic
    action_type: continuous
    grade_pct: [-4.0, 8.0]
    ego_category: {V1: 0.4, V2: 0.3, V3: 0.3}
    ego_load_kg: random
algo: ppo
policy: MlpPolicy
total_timesteps: 360000   # budget history: docs/results/README.md, "Budget matters"
n_envs: 1
vec_env: dummy   # two runs train side by side on the 2 cores; subproc works too
normalize: {obs: true, reward: false}
hyperparams:
  n_steps: 2048
  batch_size: 256
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.005
  policy_kwargs: {net_arch: [64, 64]}
eval: {freq_steps: 25000, episodes: 20}
checkpoint_freq_steps: 25000
seed: 0
