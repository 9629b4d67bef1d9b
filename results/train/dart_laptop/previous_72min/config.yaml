# dart_drake.rl.config.TrainConfig (non-default fields)
env:
  reward:
    mpr_weight: 1.0
    ltl_reward: true
encoder:
  vocab_size: 31
dart:
  action_steps: 10
planner: affordance
utd: 0.0625
eval_episodes_per_instance: 1
checkpoint_every: 20000
reason: 'From benchmarks/learner.py on this shared 2-core machine (load average 5-6.5
  from other jobs, so every timing is pessimistic; results/learner_benchmark.json):
  a batch-256 update costs 240-460 ms, dominated by action improvement at ~25-33 ms
  per step (DIPO''s 20 steps alone: 250 ms); critic with target sample 25-57 ms, denoiser
  6-18 ms, encoder 4-9 ms with the frozen PointNet features; one action 2.4-9 ms.
  The learner shares the 2 cores with the 2 workers (bare workers: 25 env steps/s
  under that load, ~200 when quiet per results/env_benchmark.json), so it may take
  only a small share of the CPU: 1 update per 32 env steps (utd 0.03125), 10 action-improvement
  steps (half DIPO''s), DIPO''s batch 256. Measured with these: training kept 55.5%
  of the bare workers'' rate (13.9 vs 25.1 env steps/s, 600 steps, load 5.7-6.5),
  short of the 70% target; re-measure on a quiet machine before the long run (1M env
  steps = ~31k updates).'
