"""Evaluation and analysis library code (golden episodes, oracle failure analysis,
reward-stage profiles, pretraining tables); thin CLIs live in ``scripts/``."""
