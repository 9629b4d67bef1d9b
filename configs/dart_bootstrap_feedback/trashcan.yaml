# dart_bootstrap on Trashcan with the STATE-FEEDBACK expert (PRIVILEGED): the same as
# configs/dart_bootstrap/trashcan.yaml except that the demos and every DAgger round are acted and
# labelled by dart_drake/oracle/feedback.py (its action is a function of the state, so its
# labels on a cloned policy's states are corrections; the phase-machine oracle's are not,
# results/bootstrap.md). Demos in their own directory.
# All in one: CONFIG=configs/dart_bootstrap_feedback/trashcan.yaml scripts/dagger_chain.sh trashcan OUT
# Schema: dart_drake.rl.config.TrainConfig (yaml_load_typed; unknown keys are errors).
env:
  family: trashcan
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
  action_lr: 0.0003    # not DIPO's 0.03 (reason; docs/rl.md "Oracle-bootstrapped DART")
  prediction: sample   # the actor predicts the clean action, not the paper's ε (reason)
planner: affordance
bootstrap:
  enabled: true
  demos: runs/demos_feedback/trashcan
  demo_episodes_per_instance: 20
  demo_action_noise: 0.1   # DART-style disturbance of the executed actions
  demo_expert: feedback    # the state-feedback expert labels the demos and the DAgger rounds
  bc_updates: 20000
  bc_batch_size: 256
  critic_warm_start: mc
  critic_updates: 2000
  planner_rounds: 10
  demo_share: 0.25
  improve_demo_actions: false
  critic_only_updates: 500   # the online phase's first updates train the critics alone (reason)
  eval_after_bc: true
env_steps: 75000
workers: 2
backend: local
warmup_steps: 2000     # the bootstrapped policy acts; the first online update after it
utd: 0.0625
batch_size: 256
buffer_capacity: 200000
eval_every: 0          # the BC-only and the final in-loop evaluations (1 episode/instance)
eval_episodes_per_instance: 1
checkpoint_every: 10000
log_every: 1000
seed: 0
reason: >-
  configs/dart_bootstrap/trashcan.yaml with the state-feedback expert
  (dart_drake/oracle/feedback.py) in place of the phase-machine oracle, for
  scripts/dagger_chain.sh (CONFIG=this file); the budget and its reasons are that file's.
