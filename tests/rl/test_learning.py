"""Known-answer learning test: on the point-mass LTL task (dart_drake/rl/toy.py) DART
reads the instruction. Fixed seeds and budget (12 000 env steps, 1200 updates each);
either assertion can fail."""

import numpy as np
import torch

from dart_drake.rl import toy


def test_dart_follows_every_instruction_and_the_ltl_blind_learner_cannot():
    torch.manual_seed(0)
    dart = toy.evaluate(toy.train("transformer", seed=0))
    blind = toy.evaluate(toy.train("zero", seed=0))
    print("success per instruction", dict(zip(toy.INSTRUCTIONS, dart, strict=True)),
          "LTL zeroed", dict(zip(toy.INSTRUCTIONS, blind, strict=True)))
    assert min(dart) >= 0.9, dart
    # single-goal instructions: without the LTL input the start state does not say
    # which goal, and the budget does not allow visiting both
    assert np.mean(blind[:2]) <= 0.6, blind
