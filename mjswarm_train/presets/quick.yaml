# quick: one drone, no obstacles, a random goal each episode. Learns to take off, fly to
# the goal and hold it within minutes on a 2-core CPU. Trains on 4 s episodes (more
# take-offs per sample); evaluates on the paper's 15 s episodes (reach AND hold).
# A plain MLP: with one drone there are no neighbour or obstacle tokens to attend over,
# and on this CPU its PPO update is ~40x cheaper than the attention model's (measured),
# so ten epochs per rollout cost less than the rollout itself.
name: quick
env:
  num_drones: 1
  num_neighbors: 2
  obstacle_density: 0.0
  scenario: random_goals
  episode_steps: 400
vec_env:
  backend: direct
  num_worlds: 64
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
  lr_schedule: linear   # a settled final policy
  n_steps: 128
  batch_size: 2048
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
replay:
  mode: "off"          # one drone, no obstacles: nothing to collide with
curriculum:
  ramp_steps: 0
run:
  total_timesteps: 5.0e+6
  threads: 1
  eval_every: 1.0e+6
  eval_episodes: 20
  eval_episode_steps: 1500
  checkpoint_every: 1.0e+6
