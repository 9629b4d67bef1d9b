# DART on Laptop: train on the seen instances with the Full instruction set.
# Schema: dart_drake.rl.config.TrainConfig (yaml_load_typed; unknown keys are errors).
env:
  family: laptop
  split: seen
  instruction_set: full
encoder:
  pointnet: results/pretrain/segmentation/best.pt   # frozen; features stored at collection
  finetune_pointnet: false
  ltl: transformer
dart:
  diffusion_steps: 5
  variance: beta
  action_steps: 20
planner: none          # the contact planner lands with dart_drake/rl/planner.py
env_steps: 1000000
workers: 2
backend: local
warmup_steps: 10000
utd: 0.25
batch_size: 256
buffer_capacity: 1000000
eval_every: 100000
eval_episodes_per_instance: 2
checkpoint_every: 50000
log_every: 2000
seed: 0
reason: >-
  utd, batch and action_steps: DIPO's batch 256 and 20 action steps; utd 0.25
  provisional until benchmarks/learner.py's numbers (see results/learner_benchmark.json).
