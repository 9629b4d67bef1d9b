"""Evaluation and analysis library code; thin CLIs live in ``scripts/``, outputs in
``results/``.

* :mod:`dart_drake.eval.golden` — golden episodes (``scripts/record_golden.py``);
* :mod:`dart_drake.eval.oracle_failures` — replay and classify failed oracle episodes
  (``scripts/oracle_failures.py``);
* :mod:`dart_drake.eval.reward_stages` — the reward stages the oracle passes through
  (``scripts/oracle_reward_stages.py``);
* :mod:`dart_drake.eval.pretrain_tables` — results/pretrain.md's tables
  (``scripts/pretrain_tables.py``);
* :mod:`dart_drake.eval.pretrain_confusion` — a segmenter's confusion matrices
  (``scripts/pretrain_confusion.py``).

Nothing is imported here: each module pulls in only what it needs. The two pretraining
modules import torch (through :mod:`dart_drake.nn`); the others are Drake-facing and
torch-free.
"""
