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
reason: 'Reward: DART''s (paper Sec. III-C): DexArt''s dense r_env plus r_MPR (weight
  1, clipped at 10 1/m) to the contact planner''s MPO plus the TL-MDP bonus of Eq.
  4 (r_phi 10), with the affordance contact planner on (its PlannerConfig defaults).
  Speed, from benchmarks/learner.py on this shared 2-core machine (load average 5-6.5
  from other jobs, so every timing is pessimistic; results/learner_benchmark.json):
  a batch-256 update costs 240-460 ms, dominated by action improvement at ~25-33 ms
  per step (DIPO''s 20 steps alone: 250 ms); critic with target sample 25-57 ms, denoiser
  6-18 ms, encoder 4-9 ms with the frozen PointNet features; one action 2.4-9 ms.
  The learner shares the 2 cores with the 2 workers, so it may take only a share of
  the CPU: 10 action-improvement steps (half DIPO''s), DIPO''s batch 256, and 1 update
  per 16 env steps (utd 0.0625). The 15-minute pilot at utd 1/32 (results/train/dart_laptop_pilot)
  collected 37.9 env steps/s in training, 66 in the random warm-up, so a 2-hour run
  is ~0.27 M env steps but only ~8k updates at 1/32; 1/16 trades ~30 % of the env
  steps (~28 env steps/s measured in the first minutes of the issue-13 run) for twice
  the updates per sample, the scarcer of the two at this budget.'
