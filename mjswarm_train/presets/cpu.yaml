# cpu: the paper's base setting (8 drones, 20 % density, 0.6 m cylinders, K = 2, mixed
# scenarios) with a small model that trains usefully on a 2-core laptop. Measured here side
# by side: the 32-wide attention model (2 epochs, 15 s episodes) reached 0.02 success and
# 4.7 m final distance after 30 M drone-steps (75 min); this plain MLP (4 epochs, 4 s
# training episodes, 15 s evaluations) reached 0.33 success and 1.0 m after 25 M (16 min):
# on this CPU the attention update is ~40x slower than an MLP's. The paper preset keeps
# the attention model.
name: cpu
env:
  num_drones: 8
  num_neighbors: 2
  obstacle_density: 0.2
  obstacle_size: 0.6
  scenario: mix
  episode_steps: 400       # 4 s training episodes; evaluations run 15 s (run section)
vec_env:
  backend: direct
  num_worlds: 16          # 128 drone slots
  normalize_obs: true
policy:
  kind: mlp
  hidden: 64
  heads: 4
  activation: tanh
  head_layers: [64]
  separate_critic: true
  log_std_init: -1.3
ppo:
  learning_rate: 3.0e-4
  n_steps: 128
  batch_size: 4096
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
replay:
  mode: auto
curriculum:
  start_scale: 0.0
  ramp_steps: 3.0e+7      # the paper's 30 % of training
run:
  total_timesteps: 1.0e+8
  threads: 1
  eval_every: 5.0e+6
  eval_episode_steps: 1500
  eval_episodes: 32
  checkpoint_every: 2.0e+6
