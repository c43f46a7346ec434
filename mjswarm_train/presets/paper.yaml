# paper: the paper's sizes and PPO settings (section III-C/D, FACTS.md): 256-wide
# encoders, 4 attention heads, lr 1e-4, gamma 0.99, GAE lambda 1.0, clip 0.1, rollout 128,
# batch 1024, one epoch, no entropy bonus, 1e9 steps with the collision penalty ramped
# over the first 3e8. Days on a CPU; meant for a bigger machine.
name: paper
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
  hidden: 256
  heads: 4
  activation: tanh
  head_layers: [256]
  separate_critic: true
  log_std_init: -1.3
ppo:
  learning_rate: 1.0e-4
  n_steps: 128
  batch_size: 1024
  n_epochs: 1
  gamma: 0.99
  gae_lambda: 1.0
  clip_range: 0.1
  ent_coef: 0.0
replay:
  mode: auto
curriculum:
  start_scale: 0.0
  ramp_steps: 3.0e+8
run:
  total_timesteps: 1.0e+9
  threads: 2
  eval_every: 2.0e+7
  eval_episodes: 64
  checkpoint_every: 1.0e+7
