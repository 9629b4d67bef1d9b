# DART on Laptop: train on the seen instances with the Full instruction set.
# Schema: dart_drake.rl.config.TrainConfig (yaml_load_typed; unknown keys are errors).
env:
  family: laptop
  split: seen
  instruction_set: full
  reward:              # DART's reward: r_env (DexArt's dense terms) + r_MPR + the TL-MDP bonus
    mpr_weight: 1.0
    ltl_reward: true
encoder:
  pointnet: results/pretrain/segmentation/best.pt   # frozen; features stored at collection
  finetune_pointnet: false
  ltl: transformer
dart:
  diffusion_steps: 5
  variance: beta
  action_steps: 10
planner: affordance    # the paper's contact planner (rl/planner.py; settings: contact_planner defaults)
env_steps: 1000000
workers: 2
backend: local
warmup_steps: 10000
utd: 0.0625
batch_size: 256
buffer_capacity: 1000000
# periodic evaluation in the learner's process (workers wait): 17 instances x 1 episode
# x <= 250 steps each time; the final 20-per-instance evaluation is scripts/evaluate.py
eval_every: 100000
eval_episodes_per_instance: 1
checkpoint_every: 20000
log_every: 2000
seed: 0
reason: >-
  Reward: DART's (paper Sec. III-C): DexArt's dense r_env plus r_MPR (weight 1, clipped at
  10 1/m) to the contact planner's MPO plus the TL-MDP bonus of Eq. 4 (r_phi 10), with the
  affordance contact planner on (its PlannerConfig defaults). Speed, from
  benchmarks/learner.py on this shared 2-core machine (load average 5-6.5 from other
  jobs, so every timing is pessimistic; results/learner_benchmark.json): a batch-256
  update costs 240-460 ms, dominated by action improvement at ~25-33 ms per step (DIPO's
  20 steps alone: 250 ms); critic with target sample 25-57 ms, denoiser 6-18 ms, encoder
  4-9 ms with the frozen PointNet features; one action 2.4-9 ms. The learner shares the
  2 cores with the 2 workers, so it may take only a share of the CPU: 10
  action-improvement steps (half DIPO's), DIPO's batch 256, and 1 update per 16 env steps
  (utd 0.0625). The 15-minute pilot at utd 1/32 (results/train/dart_laptop_pilot)
  collected 37.9 env steps/s in training, 66 in the random warm-up, so a 2-hour run is
  ~0.27 M env steps but only ~8k updates at 1/32; 1/16 trades ~30 % of the env steps
  (~28 env steps/s measured in the first minutes of the issue-13 run) for twice the
  updates per sample, the scarcer of the two at this budget.
