# dart_drake.rl.config.TrainConfig (non-default fields)
env:
  family: box
  reward:
    mpr_weight: 1.0
    ltl_reward: true
encoder:
  vocab_size: 31
  part_feature: true
dart:
  prediction: sample
  actor_lr: 0.0006
  encoder_lr: 0.0006
  action_lr: 0.0003
  action_steps: 10
  action_horizon: 4
  action_exec: 2
planner: affordance
contact_planner:
  candidates: object
  dgt_frame: part
env_steps: 0
warmup_steps: 2000
utd: 0.0625
buffer_capacity: 200000
eval_every: 0
eval_episodes_per_instance: 1
checkpoint_every: 10000
log_every: 1000
bootstrap:
  enabled: true
  demos: runs/demos_part/box
  dagger:
  - runs/demos_part_extra100/box
  demo_episodes_per_instance: 20
  demo_action_noise: 0.1
  bc_updates: 40000
  critic_updates: 2000
  planner_rounds: 10
  critic_only_updates: 500
reason: 'Budget for ~1 h of wall time on this 2-core machine, from a short nice''d
  measurement on Laptop (2026-12-16, load average 3.1-3.6 from other jobs): oracle
  demo collection 68.8 env steps/s with 2 workers (4291 steps of 33 episodes, 124.7
  s of worker time); BC 16.0 ms (20000 updates in 320 s) and MC critic 15.0 ms per
  batch-256 update; planner pretraining (33 episodes, 10 rounds) ~15 s; evaluation
  59 env steps/s in one process; online dart_bootstrap training 34 env steps/s (2
  workers, utd 1/16, batch 256, 10 action steps, 184 ms per update). box: 11 seen
  instances x 20 episodes ~ 30.8k oracle steps (results/oracle.md: seen success 0.991,
  139.1 steps per success) ~ 7.5 min; BC 20000 + critic 2000 updates ~ 6.1 min; BC-only
  and final evaluations (17 instances x 1 episode, <= 250 steps) <= 2.4 min; start-up
  ~1 min; the rest at 90 % of the measured training rate -> 75000 online env steps
  (37 min). Estimate 54 min in all. bc_updates 20000 and 20 demos per instance: on
  33 Laptop demos (noise 0.1) BC alone solved 0/4 seen episodes after 4000 updates,
  1/4 after 12000 and 1/6 after 20000 (0 unseen) while fitting its training actions:
  more demos are the lever, and a demo step costs half an online step. action_lr 0.0003:
  on the toy task DART''s 0.03 destroyed the bootstrapped policy within 500 env steps
  of the first update and 0.003 kept it (docs/rl.md), but on Faucet (2026-12-18, action_lr
  0.003, 20000 online steps after BC + one DAgger round) the rolling training success
  fell from 0.83 in the warm-up to 0.29 and the final policy solved 0/360 evaluation
  episodes; scripts/diagnostics/online_drift.py on that run''s post-BC checkpoint:
  25 online updates moved the sigma-0 action''s mean error on held-out DAgger rows
  from 0.019 to 0.052 at 0.003 (0.047 with the critic''s gradient kept out of the
  encoder, 0.047 with the encoder frozen), to 0.022 at 0.0003 (0.020 after 100), to
  0.021 with no improvement (results/train/dart_bootstrap_faucet/online_drift.jsonl).
  critic_only_updates 500 (of the 1125 updates of a 20000-step online phase; 2026-12-19):
  on Faucet and Dispenser, improving actions from the first online update on a critic
  warm-started from the demos'' Monte-Carlo returns took BC''s 0.727 / 0.691 seen
  success to 0.255 / 0.223 (results/bootstrap.md); the critics first learn TD on online
  data. The 20-episode evaluation (scripts/evaluate.py) is extra. prediction sample:
  on the Laptop demos, held out by episode, after 10000 BC updates the paper''s epsilon
  target missed the oracle''s arm commands by 0.058 (0.276 on first frames, where
  they saturate at +-1 and flip with the object''s pose), the clean-action target
  by 0.025 (0.027), as plain regression does; BC alone then solved 1/66 seen validation
  episodes against 0/33 (results/train/dart_bootstrap_laptop_pilot/diagnostics/README.md).'
