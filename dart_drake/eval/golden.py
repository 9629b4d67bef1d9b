"""Golden episodes: a fixed, seeded random-action episode per family, recorded so that
a refactor can prove the env unchanged bit for bit.

``record_golden(family)`` runs ``<family>/seen/000`` for ``GOLDEN_STEPS`` control steps
from ``reset(seed=GOLDEN_SEED)`` with seeded uniform actions in ±``GOLDEN_AMPLITUDE``
plus a constant palm drift towards the object (``GOLDEN_DRIFT``), and returns every
observation, reward and LTL/task output as arrays. Point clouds are kept as a SHA-256
digest per step (plus the first frame in full, to show what changed); everything else
in full. ``compare_golden(a, b)`` lists the keys that differ.

Record with ``python scripts/record_golden.py``; ``tests/envs/test_golden_episodes.py``
replays them. Re-record only for a documented, intended change of the env.
"""

from __future__ import annotations

import hashlib

import numpy as np

GOLDEN_STEPS = 60
GOLDEN_SEED = 7
GOLDEN_AMPLITUDE = 0.4
#: A constant palm drift (forward and down, world frame) under the noise, so that the
#: hand reaches the object within the episode and contacts, stages and safety
#: interventions are exercised, not only free motion.
GOLDEN_DRIFT = (0.35, 0.0, -0.3)
INFO_SCALARS = ("stage", "progress", "task_success", "is_success", "ltl_event",
                "ltl_satisfied", "ltl_violated", "safety_interventions", "safety_last_step")


def golden_actions(steps: int = GOLDEN_STEPS, seed: int = GOLDEN_SEED,
                   amplitude: float = GOLDEN_AMPLITUDE) -> np.ndarray:
    """The (steps, 26) seeded uniform actions of a golden episode."""
    a = np.random.default_rng(seed).uniform(-amplitude, amplitude, (steps, 26))
    a[:, :3] += GOLDEN_DRIFT
    return a


def _digest(a: np.ndarray) -> str:
    a = np.ascontiguousarray(a)
    return hashlib.sha256(a.tobytes() + str(a.dtype).encode() + str(a.shape).encode()
                          ).hexdigest()


def record_golden(family: str, steps: int = GOLDEN_STEPS, seed: int = GOLDEN_SEED,
                  env=None) -> dict[str, np.ndarray]:
    """One golden episode of ``family`` (see the module docstring) as a dict of arrays.

    The episode runs all ``steps`` even past a success (``terminated`` is recorded,
    the env keeps stepping), so every family records the same length."""
    from dart_drake.envs import DartEnv

    if env is None:
        env = DartEnv(family=family, instances=[f"{family}/seen/000"])
    obs, _ = env.reset(seed=seed)
    out: dict[str, list] = {k: [] for k in (
        "proprioception", "ltl_tokens", "mpo", "cloud_sha256", "reward", "terminated",
        "truncated", "formula", "term_names", "term_values", *INFO_SCALARS)}
    first_cloud = obs["point_cloud"].copy()
    for action in golden_actions(steps, seed):
        obs, reward, terminated, truncated, info = env.step(action)
        if "failure" in info:
            raise RuntimeError(f"golden episode of {family} hit a solver failure: "
                               f"{info['failure']}")
        out["proprioception"].append(obs["proprioception"])
        out["ltl_tokens"].append(obs["ltl_tokens"])
        out["mpo"].append(obs["mpo"])
        out["cloud_sha256"].append(_digest(obs["point_cloud"]))
        out["reward"].append(reward)
        out["terminated"].append(terminated)
        out["truncated"].append(truncated)
        out["formula"].append(info["formula"])
        terms = info["reward_terms"]
        out["term_names"] = sorted(terms)
        out["term_values"].append([terms[k] for k in sorted(terms)])
        for k in INFO_SCALARS:
            out[k].append(info[k])
    rec = {k: np.asarray(v) for k, v in out.items()}
    rec["first_cloud"] = first_cloud
    return rec


#: floats may differ by this much relative to the array's largest magnitude (at least 1):
#: the last bits of numpy's BLAS kernels differ between CPUs (~1e-16 relative seen here);
#: a real change of the env moves them by orders of magnitude more
GOLDEN_RTOL = 1e-9


def compare_golden(expected: dict, actual: dict, rtol: float = GOLDEN_RTOL) -> list[str]:
    """Keys whose arrays differ, [] when they agree: floats to ``rtol`` of the array's
    scale (NaN-safe), everything else (integers, flags, the point clouds' digests)
    exactly."""
    bad = []
    for key in sorted(set(expected) | set(actual)):
        if key not in expected or key not in actual:
            bad.append(f"{key} (missing)")
            continue
        a, b = np.asarray(expected[key]), np.asarray(actual[key])
        if a.shape != b.shape:
            bad.append(f"{key} (shape {a.shape} vs {b.shape})")
            continue
        if a.dtype.kind == "f" and b.dtype.kind == "f":
            scale = max(1.0, float(np.nanmax(np.abs(a), initial=0.0)))
            same = np.isclose(a, b, rtol=0.0, atol=rtol * scale, equal_nan=True)
        else:
            same = a == b
        if not np.all(same):
            where = ""
            if a.ndim:
                rows = np.nonzero(~np.all(np.asarray(same).reshape(a.shape[0], -1), axis=1))[0]
                where = f" first at step {int(rows[0])}" if len(rows) else ""
            bad.append(f"{key}{where}")
    return bad
