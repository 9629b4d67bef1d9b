# Oracle-bootstrapped DART (dart_bootstrap) on Laptop: PRIVILEGED demonstrations of the
# scripted oracle, BC + critic warm start + planner pretraining, then online DART with
# the demos in every batch. Not the paper's method (configs/dart/: no demonstrations).
# Demos first: python scripts/collect_demos.py --config configs/dart_bootstrap/laptop.yaml
#   --episodes-per-instance 10 --seed 0 --out runs/demos/laptop --workers 2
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
  action_steps: 10
  action_lr: 0.003     # not DIPO's 0.03: see reason
planner: affordance
bootstrap:
  enabled: true
  demos: runs/demos/laptop
  bc_updates: 4000
  bc_batch_size: 256
  critic_warm_start: mc
  critic_updates: 1500
  planner_rounds: 10
  demo_share: 0.25
  improve_demo_actions: false
  eval_after_bc: true
env_steps: 40000
workers: 2
backend: local
warmup_steps: 2000     # the bootstrapped policy acts; updates start after it
utd: 0.0625
batch_size: 256
buffer_capacity: 200000
eval_every: 0          # the BC-only and the final in-loop evaluations (1 episode/instance)
eval_episodes_per_instance: 1
checkpoint_every: 10000
log_every: 1000
seed: 0
reason: >-
  MEASURE
