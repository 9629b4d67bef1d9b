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
  action_steps: 10
planner: none          # the contact planner lands with dart_drake/rl/planner.py
env_steps: 1000000
workers: 2
backend: local
warmup_steps: 10000
utd: 0.03125
batch_size: 256
buffer_capacity: 1000000
eval_every: 100000
eval_episodes_per_instance: 2
checkpoint_every: 50000
log_every: 2000
seed: 0
reason: >-
  From benchmarks/learner.py on this 2-core machine (load average ~5 from other jobs,
  so the timings are pessimistic; results/learner_benchmark.json): one batch-256 update
  costs 240-340 ms, of which action improvement is ~25 ms per step (20 DIPO steps: 250
  ms; critic with target sample 50 ms, denoiser 6-15 ms, encoder 7-9 ms with frozen
  PointNet features); an action costs 2.4-7 ms. The learner shares the 2 cores with the
  2 workers (bare: 43 env steps/s under that load, ~200 when quiet), so to keep >= 70%
  of the workers' rate the learner may take ~30% of the CPU: ~4 ms of learner time per
  env step, i.e. 1 update per 32 env steps (utd 0.03125), action_steps 10 (half of
  DIPO's 20; the update is dominated by them), DIPO's batch 256. 1M env steps then
  make ~31k updates. Re-measure on a quiet machine before the long run.
