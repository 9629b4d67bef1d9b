"""Known-answer test of oracle-bootstrapped DART (rl/bootstrap.py) on the point-mass LTL
task (rl/toy.py): with a handful of scripted demonstrations (rl/toy_bootstrap.py, a
controller that reads the remaining formula) ``dart_bootstrap`` reaches the success
threshold (>= 0.9 on every instruction, sigma = 0) in at most a quarter of the env steps
DART without demonstrations needs (the demos' own env steps counted), and its online
phase keeps the bootstrapped policy and the demos' actions. Fixed seeds; every assertion
can fail (BC that does not learn, mixed batches that rewrite the demos, an online phase
that destroys the policy)."""

import torch

from dart_drake.rl import toy, toy_bootstrap


def test_bootstrap_reaches_threshold_in_a_quarter_of_darts_env_steps():
    torch.manual_seed(0)
    boot = toy_bootstrap.steps_to_threshold(bootstrap=True, seed=0)
    dart = toy_bootstrap.steps_to_threshold(bootstrap=False, seed=0)
    print("dart_bootstrap", {k: v for k, v in boot.items() if k != "curve"},
          "DART", {k: v for k, v in dart.items() if k != "curve"}, "curve", dart["curve"])
    assert boot["steps"] is not None, boot["curve"]
    # DART that never reaches it within the budget needs more than the budget
    dart_steps = dart["steps"] if dart["steps"] is not None else 12_000
    assert boot["steps"] <= dart_steps / 4, (boot["steps"], dart_steps)


def test_online_phase_keeps_the_bootstrapped_policy_and_the_demo_actions():
    torch.manual_seed(0)
    res = toy_bootstrap.online_after_bootstrap(seed=0, online_steps=3000)
    print(dict(zip(toy.INSTRUCTIONS, res["final"], strict=True)), res)
    assert min(res["bc"]) >= 0.9, res
    assert min(res["final"]) >= 0.9, res
    assert res["demo_actions_unchanged"], res
