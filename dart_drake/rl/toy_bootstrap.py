"""``dart_bootstrap`` on the point-mass LTL task (``rl/toy.py``): scripted demonstrations
and the env-step count to a success threshold, with and without them (the known-answer
test, tests/rl/test_bootstrap_learning.py).

The scripted controller plays the oracle's role: it reads the *remaining* formula
(privileged only in that it gets the formula object rather than its tokens) and heads at
full speed for the nearest region whose proposition would progress it.
"""

from __future__ import annotations

import numpy as np

from dart_drake.ltl import progress
from dart_drake.rl import toy
from dart_drake.rl.bootstrap import bc_pretrain, critic_warm_start
from dart_drake.rl.demo_set import DemoSet


def scripted_actions(env: toy.PointMassLtl) -> np.ndarray:
    """(num_envs, 2): towards the nearest region that progresses each env's formula."""
    out = np.zeros((env.num_envs, 2), np.float32)
    for i in range(env.num_envs):
        f = env.formula[i]
        useful = [p for p in toy.CENTRES if progress(f, frozenset({p})) != f]
        if useful:
            c = min((toy.CENTRES[p] for p in useful),
                    key=lambda c: np.linalg.norm(c - env.pos[i]))
            out[i] = np.clip((c - env.pos[i]) / toy.SPEED, -1.0, 1.0)
    return out


def collect_demos(agent, episodes: int, seed: int, gamma: float) -> tuple[DemoSet, int]:
    """``episodes`` scripted episodes (one per env, instructions drawn by the env),
    the successful ones as a :class:`DemoSet`; returns it and the env steps spent."""
    env = toy.PointMassLtl(episodes)
    obs, _ = env.reset(seed=seed)
    rows: list[list] = [[] for _ in range(episodes)]
    ok = np.zeros(episodes, bool)
    active = np.ones(episodes, bool)
    steps = 0
    while active.any():
        a = scripted_actions(env)
        nxt, r, term, trunc, infos = env.step(a)
        steps += int(active.sum())
        for i in np.flatnonzero(active):
            o2 = infos["final_obs"][i] if term[i] or trunc[i] else {k: v[i] for k, v in
                                                                  nxt.items()}
            rows[i].append(({k: v[i] for k, v in obs.items()}, a[i], r[i], o2, term[i]))
            if term[i] or trunc[i]:
                active[i] = False
                ok[i] = bool(infos["final_info"]["is_success"][i])
        obs = nxt
    kept = [rows[i] for i in range(episodes) if ok[i]]
    flat = [t for ep in kept for t in ep]
    enc = agent.encoder

    def stored(k):
        return enc.compact({f: np.stack([t[k][f] for t in flat]) for f in flat[0][k]})

    demos = DemoSet.from_arrays(
        enc.stored_specs(env.max_len, 0), env.act_dim, stored(0), stored(3),
        np.stack([t[1] for t in flat]), np.array([t[2] for t in flat], np.float32),
        np.array([t[4] for t in flat]), np.concatenate(
            [np.full(len(ep), e) for e, ep in enumerate(kept)]), gamma,
        [{"instance": "toy", "cloud": None, "dgt": None} for _ in kept])
    return demos, steps


#: Action improvement's β in the online phase after bootstrapping. Measured here (seed 0,
#: 24 demos, 4000 online env steps, success per instruction every 500): DART's 0.03
#: turns the BC policy's 1.0/1.0/1.0 into 0.0/0.0/0.0 within 500 env steps of the first
#: update (with the critic warm-started or not, and still after 1000-2000 steps of
#: updates without improvement), no improvement keeps 1.0 (2000 steps), 0.003 keeps >= 0.8
#: throughout and 1.0 at the end: the improvement steps Adam takes are ~β whatever the
#: critic's gradient, and the early critic is wrong off the demos' actions.
BOOTSTRAP_ACTION_LR = 0.003


def bootstrap_agent(seed: int = 0, demo_episodes: int = 24, bc_updates: int = 300,
                    critic_updates: int = 200):
    """toy.make_agent after BC and the MC critic warm start on ``demo_episodes``
    scripted demos; returns (agent, demos, demo env steps)."""
    agent = toy.make_agent("transformer", seed)
    demos, demo_steps = collect_demos(agent, demo_episodes, seed + 500, agent.config.gamma)
    rng = np.random.default_rng(seed + 1)
    bc_pretrain(agent, demos, bc_updates, 256, rng)
    critic_warm_start(agent, demos, critic_updates, 256, rng)
    agent.config.action_lr = BOOTSTRAP_ACTION_LR
    return agent, demos, demo_steps


def steps_to_threshold(bootstrap: bool, seed: int = 0, budget: int = 12_000,
                       eval_every: int = 1000, threshold: float = 0.9,
                       demo_episodes: int = 24, bc_updates: int = 300,
                       critic_updates: int = 200, eval_episodes: int = 30) -> dict:
    """Env steps until the σ = 0 success of *every* instruction is ≥ ``threshold``
    (``toy.evaluate``), with toy.train's DART; ``bootstrap`` first collects
    ``demo_episodes`` scripted demos (their env steps count), runs BC and the MC critic
    warm start (:func:`bootstrap_agent`), evaluates (BC alone, 0 online steps), then
    trains online with the demos in a quarter of each batch and no random warm-up.
    ``steps`` is None when the budget ran out. Returns {"steps", "online_steps",
    "demo_steps", "demo_transitions", "curve": [(steps, rates)]}."""
    demos, demo_steps, curve = None, 0, []
    if bootstrap:
        agent, demos, demo_steps = bootstrap_agent(seed, demo_episodes, bc_updates,
                                                   critic_updates)
    else:
        agent = toy.make_agent("transformer", seed)
    found = {"online": None, "next": eval_every}

    def check(online_steps: int, ag) -> bool:
        if online_steps < found["next"] and online_steps > 0:
            return False
        found["next"] = online_steps - online_steps % eval_every + eval_every
        rates = toy.evaluate(ag, episodes=eval_episodes)
        curve.append((demo_steps + online_steps, rates))
        if min(rates) >= threshold:
            found["online"] = online_steps
            return True
        return False

    if not (bootstrap and check(0, agent)):
        toy.train("transformer", env_steps=budget, seed=seed, agent=agent, demos=demos,
                  warmup=0 if bootstrap else 2000,
                  callback=check)
    online = found["online"]
    return {"steps": None if online is None else demo_steps + online,
            "online_steps": online, "demo_steps": demo_steps,
            "demo_transitions": 0 if demos is None else len(demos), "curve": curve}


def online_after_bootstrap(seed: int = 0, online_steps: int = 3000,
                           demo_episodes: int = 24, eval_episodes: int = 30) -> dict:
    """Success per instruction after BC and after ``online_steps`` of online DART with
    the demos in a quarter of each batch (updates from 500 transitions on)."""
    agent, demos, _ = bootstrap_agent(seed, demo_episodes)
    bc = toy.evaluate(agent, episodes=eval_episodes)
    toy.train("transformer", env_steps=online_steps, seed=seed, agent=agent, demos=demos,
              warmup=0, learning_starts=500)
    kept = int(np.all(demos.buffer.policy_actions[: len(demos)]
                      == demos.buffer.actions[: len(demos)]))
    return {"bc": bc, "final": toy.evaluate(agent, episodes=eval_episodes),
            "demo_actions_unchanged": bool(kept)}
