name: cpu
env:
  num_drones: 8
  num_neighbors: 2
  obstacle_density: 0.2
  obstacle_size: 0.6
  scenario: mix
  thrust_noise: 1.0
  sensor_noise: 1.0
  episode_steps: 400
  reward_weights: {}
  shaping_scale: 0.005
  observation: {}
  obstacle_density_range: null
  obstacle_size_range: null
vec_env:
  backend: direct
  num_worlds: 16
  normalize_obs: true
  normalize_reward: false
  clip_obs: 10.0
policy:
  kind: mlp
  hidden: 64
  heads: 4
  activation: tanh
  head_layers:
  - 64
  separate_critic: true
  log_std_init: -1.3
  ortho_init: true
ppo:
  learning_rate: 0.0003
  lr_schedule: constant
  n_steps: 128
  batch_size: 4096
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
replay:
  mode: auto
  checkpoint_interval: 0.5
  history: 3.0
  rewind: 1.5
  min_time: 1.5
  event_spacing: 5.0
  capacity: 20
  replay_prob: 0.75
  max_replays: 10
  enable_floor_fraction: 0.05
curriculum:
  start_scale: 0.0
  ramp_steps: 30000000
run:
  total_timesteps: 100000000
  seed: 0
  threads: 1
  rollout_threads: 1
  eval_every: 5000000
  eval_episodes: 32
  eval_episode_steps: 1500
  checkpoint_every: 2000000
  keep_checkpoints: 3
  progress_bar: true
