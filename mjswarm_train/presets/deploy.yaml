# deploy: the on-board model, the paper's size (hidden 10, one attention head; QuadSwarm's
# export used 16): 1574 parameters, fits the Crazyflie's Cortex-M4; otherwise the cpu preset.
name: deploy
env:
  num_drones: 8
  num_neighbors: 2
  obstacle_density: 0.2
  obstacle_size: 0.6
  scenario: mix
  episode_steps: 1500
vec_env:
  backend: direct
  num_worlds: 16
  normalize_obs: true
policy:
  kind: attention
  hidden: 10
  heads: 1
  activation: tanh
  head_layers: [10]
  separate_critic: true
  log_std_init: -1.3
ppo:
  learning_rate: 3.0e-4
  n_steps: 128
  batch_size: 4096
  n_epochs: 2
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
replay:
  mode: auto
curriculum:
  start_scale: 0.0
  ramp_steps: 3.0e+7
run:
  total_timesteps: 1.0e+8
  threads: 1
  eval_every: 5.0e+6
  eval_episodes: 32
  checkpoint_every: 2.0e+6
