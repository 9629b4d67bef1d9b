"""BC's options in rl/bootstrap.py. Input noise (``bootstrap.bc_obs_noise``): the noise
has the requested size per feature, leaves the tokens alone, changes nothing but the
inputs (the batches and the diffusion noise are the run's without it), and BC still fits
the demos with it. The cosine learning rate (``bootstrap.bc_lr_schedule``): its factors,
and the optimizers' rates restored after BC."""

import numpy as np
import pytest
import torch

from dart_drake.rl.bootstrap import (
    bc_lr_factor,
    bc_pretrain,
    bc_weights,
    feature_stds,
    noisy_obs,
)
from dart_drake.rl.config import BootstrapConfig
from tests.rl.rl_helpers import tiny_agent, tiny_demos


def test_feature_stds_are_the_per_column_stds_of_the_float_keys():
    agent = tiny_agent(seed=0)
    demos = tiny_demos(agent)
    stds = feature_stds(demos)
    assert set(stds) == {"proprio", "mpo"}  # ltl_tokens (int16) left out
    for k, s in stds.items():
        rows = demos.buffer.obs[k][: len(demos)].astype(np.float64)
        expect = np.sqrt(((rows - rows.mean(0)) ** 2).mean(0))
        np.testing.assert_allclose(s, expect, rtol=1e-5)


def test_noisy_obs_adds_noise_of_level_times_std_per_column():
    rng = np.random.default_rng(0)
    n = 20000
    obs = {"ltl_tokens": rng.integers(0, 9, (n, 4)).astype(np.int16),
           "proprio": np.zeros((n, 3), np.float32),
           "pn_feat": np.ones((n, 2), np.float16)}
    stds = {"proprio": np.array([1.0, 0.1, 0.0], np.float32),
            "pn_feat": np.array([2.0, 0.5], np.float32)}
    out = noisy_obs(obs, stds, 0.3, np.random.default_rng(1))
    np.testing.assert_array_equal(out["ltl_tokens"], obs["ltl_tokens"])
    assert out["pn_feat"].dtype == np.float16 and out["proprio"].dtype == np.float32
    for k in stds:
        d = out[k].astype(np.float64) - obs[k]
        np.testing.assert_allclose(d.std(0), 0.3 * stds[k], rtol=0.03, atol=1e-3)
        np.testing.assert_allclose(d.mean(0), 0.0, atol=0.02)
    np.testing.assert_array_equal(obs["proprio"], 0.0)  # the input is not modified


def _run(noise: float, updates: int = 5):
    torch.manual_seed(0)
    agent = tiny_agent(seed=0)
    demos, rng = tiny_demos(agent), np.random.default_rng(3)
    if noise is None:
        bc_pretrain(agent, demos, updates, 16, rng)
    else:
        bc_pretrain(agent, demos, updates, 16, rng, obs_noise=noise)
    return [p.detach().clone() for p in bc_weights(agent)], rng.integers(0, 2**31, 4)


def test_noise_off_is_the_plain_bc_and_noise_on_changes_only_the_inputs():
    w_plain, next_plain = _run(None)
    w_zero, next_zero = _run(0.0)
    for a, b in zip(w_plain, w_zero, strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    w_noisy, next_noisy = _run(0.5)
    # the batch stream is untouched: the caller's generator is where the plain run left it
    np.testing.assert_array_equal(next_noisy, next_plain)
    assert max(float((a - b).abs().max()) for a, b in zip(w_noisy, w_plain, strict=True)) \
        > 1e-6


def test_bc_with_input_noise_still_fits_the_demo_actions():
    torch.manual_seed(0)
    agent = tiny_agent(seed=0)
    demos = tiny_demos(agent)
    stored = demos.buffer.gather(np.arange(16))["obs"]
    target = [0.6, -0.4, 0.2]
    before = np.abs(agent.act_stored(stored, deterministic=True) - target).mean()
    bc_pretrain(agent, demos, 1000, 32, np.random.default_rng(0), log_every=50,
                obs_noise=0.2)
    after = np.abs(agent.act_stored(stored, deterministic=True) - target).mean()
    assert after < 0.1 < before, (before, after)


@pytest.mark.parametrize("bad", [-0.1, 10.0, float("nan"), True])
def test_config_rejects_a_bad_noise_level_and_names_it(bad):
    with pytest.raises(ValueError, match=f"bc_obs_noise.*{bad!r}"):
        BootstrapConfig(bc_obs_noise=bad)


def test_cosine_bc_lr_factor_anneals_from_one_towards_zero():
    assert bc_lr_factor(0, 10, "constant") == bc_lr_factor(9, 10, "constant") == 1.0
    f = [bc_lr_factor(k, 4, "cosine") for k in range(4)]
    np.testing.assert_allclose(f, [1.0, (1 + np.sqrt(0.5)) / 2, 0.5, (1 - np.sqrt(0.5)) / 2])
    with pytest.raises(ValueError, match="'linear'"):
        bc_lr_factor(0, 4, "linear")


def test_cosine_bc_steps_with_the_annealed_rate_and_restores_it():
    """One cosine update is the constant one (factor 1); the second differs; afterwards
    the optimizers hold their configured rates again (the online phase's)."""
    def run(schedule, updates):
        torch.manual_seed(0)
        agent = tiny_agent(seed=0)
        lr0 = [g["lr"] for g in agent.actor_opt.param_groups]
        bc_pretrain(agent, tiny_demos(agent), updates, 16, np.random.default_rng(3),
                    lr_schedule=schedule)
        assert [g["lr"] for g in agent.actor_opt.param_groups] == lr0
        return [p.detach().clone() for p in bc_weights(agent)]

    for a, b in zip(run("cosine", 1), run("constant", 1), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    assert max(float((a - b).abs().max()) for a, b in
               zip(run("cosine", 2), run("constant", 2), strict=True)) > 1e-7
    with pytest.raises(ValueError, match="bc_lr_schedule.*'step'"):
        BootstrapConfig(bc_lr_schedule="step")
