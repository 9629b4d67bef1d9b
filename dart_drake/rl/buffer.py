"""Replay buffer of stored-form observations with writable policy actions.

Each slot holds (o, a_exec, a_pol, r, o', terminated): ``actions`` are the executed
actions (the critic's data, never changed) and ``policy_actions`` start equal to them and
are overwritten by action improvement (:meth:`ReplayBuffer.write_actions`), so the
denoiser fits the improved actions (DIPO keeps the same two copies: its critic memory and
its ``DiffusionMemory``). Observations are kept in the encoder's stored form (frozen
PointNet features float16, or float16 xyz when fine-tuning; see ``rl/encoder.py``); o and
o' have separate arrays, so a transition never depends on its neighbour.

Same-step autoreset (gymnasium ``AutoresetMode.SAME_STEP``, what ``make_rollout_workers``
gives): when env i ends at a step, the returned observation is already the next
episode's first one and ``info["final_obs"][i]`` the true o'. :func:`next_observations`
puts the true o' back before the transition is stored.

Only ``terminated`` cuts the bootstrap (TL-MDP termination: success, satisfied or violated
instruction, solver failure); a truncation at the horizon bootstraps from o'.
"""

from __future__ import annotations

import numpy as np


def next_observations(next_obs: dict, infos: dict, done: np.ndarray) -> dict:
    """The true o' of each env: ``next_obs`` with the rows of ended envs replaced by
    ``infos["final_obs"]`` (numpy dicts, batched). Raises if a done row has none."""
    done = np.asarray(done, bool)
    if not done.any():
        return next_obs
    finals = infos.get("final_obs")
    mask = infos.get("_final_obs", None)
    if finals is None:
        raise ValueError("an env ended but infos has no 'final_obs' (same-step autoreset "
                         "expected)")
    out = {k: np.array(v, copy=True) for k, v in next_obs.items()}
    for i in np.flatnonzero(done):
        if mask is not None and not mask[i]:
            raise ValueError(f"env {i} ended but infos['_final_obs'][{i}] is False")
        fo = finals[i] if not isinstance(finals, dict) else {k: v[i] for k, v in
                                                             finals.items()}
        for k in out:
            out[k][i] = fo[k]
    return out


def final_infos(infos: dict, done: np.ndarray) -> list[dict | None]:
    """Per env: the last step's info dict of an ended episode, else None."""
    finals = infos.get("final_info")
    out: list[dict | None] = [None] * len(done)
    if finals is None:
        return out
    for i in np.flatnonzero(np.asarray(done, bool)):
        if isinstance(finals, dict):  # gymnasium's batched info dict
            out[i] = _info_row(finals, i)
        else:
            out[i] = finals[i]
    return out


def _info_row(batched: dict, i: int) -> dict:
    """Env i's entries of a gymnasium batched info dict (masks ``_key`` respected)."""
    row = {}
    for k, v in batched.items():
        if k.startswith("_") or (f"_{k}" in batched and not batched[f"_{k}"][i]):
            continue
        row[k] = _info_row(v, i) if isinstance(v, dict) else v[i]
    return row


class ReplayBuffer:
    """Ring buffer; ``specs`` name -> (per-item shape, dtype) of the stored observation."""

    def __init__(self, capacity: int, specs: dict[str, tuple[tuple, np.dtype]],
                 act_dim: int, max_gib: float = 8.0) -> None:
        if isinstance(capacity, bool) or int(capacity) != capacity or capacity < 1:
            raise ValueError(f"capacity must be a positive int, got {capacity!r}")
        self.capacity, self.act_dim, self.specs = int(capacity), int(act_dim), dict(specs)
        need = self.estimate_bytes(self.capacity, self.specs, self.act_dim)
        if need > max_gib * 2**30:
            raise ValueError(f"replay buffer of capacity {capacity} needs {need / 2**30:.2f} "
                             f"GiB > max_gib={max_gib}; lower the capacity")
        self.nbytes = need
        self.obs = {k: np.zeros((self.capacity, *s), d) for k, (s, d) in self.specs.items()}
        self.next_obs = {k: np.zeros((self.capacity, *s), d)
                         for k, (s, d) in self.specs.items()}
        self.actions = np.zeros((self.capacity, self.act_dim), np.float32)
        self.policy_actions = np.zeros((self.capacity, self.act_dim), np.float32)
        self.rewards = np.zeros(self.capacity, np.float32)
        self.terminated = np.zeros(self.capacity, np.bool_)
        self.pos, self.size = 0, 0

    @staticmethod
    def estimate_bytes(capacity: int, specs: dict, act_dim: int) -> int:
        per = sum(2 * int(np.prod(s)) * np.dtype(d).itemsize for s, d in specs.values())
        per += 2 * act_dim * 4 + 4 + 1
        return int(capacity) * per

    def __len__(self) -> int:
        return self.size

    def add(self, obs: dict, actions: np.ndarray, rewards: np.ndarray, next_obs: dict,
            terminated: np.ndarray) -> np.ndarray:
        """Store a batch of B transitions (stored-form dicts); returns their slots."""
        actions = np.asarray(actions, np.float32).reshape(-1, self.act_dim)
        b = len(actions)
        if b > self.capacity:
            raise ValueError(f"batch of {b} transitions exceeds capacity {self.capacity}")
        missing = set(self.specs) - set(obs) | set(self.specs) - set(next_obs)
        if missing:
            raise ValueError(f"observation misses stored fields {sorted(missing)}")
        idx = (self.pos + np.arange(b)) % self.capacity
        for k in self.specs:
            self.obs[k][idx] = obs[k]
            self.next_obs[k][idx] = next_obs[k]
        self.actions[idx] = actions
        self.policy_actions[idx] = actions
        self.rewards[idx] = np.asarray(rewards, np.float32).reshape(b)
        self.terminated[idx] = np.asarray(terminated, bool).reshape(b)
        self.pos = int((self.pos + b) % self.capacity)
        self.size = int(min(self.size + b, self.capacity))
        return idx

    def sample(self, batch_size: int, rng: np.random.Generator) -> dict:
        """Uniform batch: {"index", "obs", "next_obs", "actions", "policy_actions",
        "rewards", "terminated"} as numpy arrays."""
        if self.size == 0:
            raise ValueError("sample from an empty replay buffer")
        idx = rng.integers(0, self.size, int(batch_size))
        return self.gather(idx)

    def gather(self, idx: np.ndarray) -> dict:
        return {"index": idx, "obs": {k: v[idx] for k, v in self.obs.items()},
                "next_obs": {k: v[idx] for k, v in self.next_obs.items()},
                "actions": self.actions[idx], "policy_actions": self.policy_actions[idx],
                "rewards": self.rewards[idx], "terminated": self.terminated[idx]}

    def write_actions(self, idx: np.ndarray, actions: np.ndarray) -> None:
        """Action improvement's write-back: policy_actions[idx] = actions (in [-1, 1])."""
        a = np.asarray(actions, np.float32).reshape(len(idx), self.act_dim)
        if not np.all(np.isfinite(a)) or np.abs(a).max(initial=0.0) > 1.0 + 1e-6:
            raise ValueError("write_actions: actions must be finite and in [-1, 1]")
        self.policy_actions[np.asarray(idx)] = a

    # ---- checkpoints -------------------------------------------------------------------
    def state_dict(self) -> dict:
        n = self.size
        return {"capacity": self.capacity, "pos": self.pos, "size": n,
                "obs": {k: v[:n].copy() for k, v in self.obs.items()},
                "next_obs": {k: v[:n].copy() for k, v in self.next_obs.items()},
                "actions": self.actions[:n].copy(),
                "policy_actions": self.policy_actions[:n].copy(),
                "rewards": self.rewards[:n].copy(), "terminated": self.terminated[:n].copy()}

    def load_state_dict(self, state: dict) -> None:
        if state["capacity"] != self.capacity:
            raise ValueError(f"buffer capacity {state['capacity']} != {self.capacity}")
        n = int(state["size"])
        for k in self.specs:
            self.obs[k][:n] = state["obs"][k]
            self.next_obs[k][:n] = state["next_obs"][k]
        for name in ("actions", "policy_actions", "rewards", "terminated"):
            getattr(self, name)[:n] = state[name]
        self.pos, self.size = int(state["pos"]), n
