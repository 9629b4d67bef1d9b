"""Two policies on the same episodes (``scripts/compare_evals.py``).

An ``evaluate.py`` or ``select_policy.py`` record lists every episode with its instance,
its seed and whether it succeeded. Two records that ran the same (instance, seed) pairs
can be compared episode by episode: the episodes that only one policy won carry the
difference, and the exact two-sided sign test on them (McNemar's exact test) is the
paired test. Fisher's exact test on the two success counts ignores the pairing; it is
reported too, because it also applies when the episode sets differ.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

SPLITS = ("seen", "unseen")


def pair_episodes(a: dict, b: dict, split: str) -> list[tuple[dict, dict]]:
    """The episodes of evaluation splits ``a`` and ``b`` (``evaluate.py``'s ``splits``)
    with the same instance and seed, as (a's, b's) pairs in a's order."""
    key = {(e["instance"], e["seed"]): e for e in b.get(split, {}).get("episodes", [])}
    return [(e, key[(e["instance"], e["seed"])]) for e in a.get(split, {}).get("episodes", [])
            if (e["instance"], e["seed"]) in key]


def fisher_p(wins: tuple[int, int], n: int) -> float:
    """Two-sided Fisher exact p of the 2×2 table (successes, failures) of two sides with
    ``wins`` successes of ``n`` episodes each."""
    from scipy.stats import fisher_exact

    return float(fisher_exact([[w, n - w] for w in wins]).pvalue)


def sign_p(only_a: int, only_b: int) -> float:
    """Exact two-sided sign test on the discordant episodes (1.0 when there are none)."""
    from scipy.stats import binomtest

    if only_a + only_b == 0:
        return 1.0
    return float(binomtest(only_a, only_a + only_b).pvalue)


@dataclass(frozen=True)
class PairedSplit:
    """One split of two records, on the episodes both ran."""

    split: str
    episodes: int
    wins_a: int
    wins_b: int
    only_a: int
    only_b: int

    @property
    def sign_p(self) -> float:
        return sign_p(self.only_a, self.only_b)

    @property
    def fisher_p(self) -> float:
        return fisher_p((self.wins_a, self.wins_b), self.episodes)

    def as_dict(self) -> dict:
        return {"split": self.split, "episodes": self.episodes, "wins_a": self.wins_a,
                "wins_b": self.wins_b, "rate_a": self.wins_a / self.episodes,
                "rate_b": self.wins_b / self.episodes, "only_a": self.only_a,
                "only_b": self.only_b, "sign_p": self.sign_p, "fisher_p": self.fisher_p}


def paired_split(a: dict, b: dict, split: str) -> PairedSplit | None:
    """``split`` of splits ``a`` and ``b`` on their shared episodes; None if none."""
    pairs = pair_episodes(a, b, split)
    if not pairs:
        return None
    won = [(bool(x["success"]), bool(y["success"])) for x, y in pairs]
    return PairedSplit(split=split, episodes=len(pairs), wins_a=sum(x for x, _ in won),
                       wins_b=sum(y for _, y in won), only_a=sum(x and not y for x, y in won),
                       only_b=sum(y and not x for x, y in won))


def load_splits(spec: str) -> dict:
    """Episodes per split from ``PATH`` (an ``evaluate.py`` record) or ``PATH[:NAME]`` (a
    ``select_policy.py`` record and one of its candidates; NAME may be left out when it
    has one), as ``{split: {"episodes": [...]}}``."""
    path, _, name = spec.partition(":")
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{path!r} is not a file")
    rec = json.loads(p.read_text())
    if "splits" in rec:
        if name:
            raise ValueError(f"{path!r} is an evaluate.py record, which has no candidates "
                             f"(drop ':{name}')")
        return rec["splits"]
    if "candidates" not in rec:
        raise ValueError(f"{path!r} is neither an evaluate.py record ('splits') nor a "
                         "select_policy.py record ('candidates')")
    cands = rec["candidates"]
    if not name:
        if len(cands) != 1:
            raise ValueError(f"{path!r} has candidates {sorted(cands)}; name one as "
                             f"{path}:NAME")
        name = next(iter(cands))
    if name not in cands:
        raise ValueError(f"no candidate {name!r} in {path!r} (it has {sorted(cands)})")
    return {rec.get("split", "seen"): {"episodes": cands[name]["records"]}}


def compare(spec_a: str, spec_b: str) -> list[PairedSplit]:
    """Every split that both records ran shared episodes on; raises if there is none."""
    a, b = load_splits(spec_a), load_splits(spec_b)
    out = [r for s in SPLITS if (r := paired_split(a, b, s)) is not None]
    if not out:
        raise ValueError(f"{spec_a!r} and {spec_b!r} share no episode (same instance and "
                         "seed) on any split")
    return out


def render(results: list[PairedSplit], name_a: str, name_b: str) -> str:
    """A Markdown table of ``results``."""
    rows = [f"| split | shared episodes | A = {name_a} | B = {name_b} | only A | only B | "
            "sign test p (paired) | Fisher p (unpaired) |", "|---|---|---|---|---|---|---|---|"]
    for r in results:
        rows.append(f"| {r.split} | {r.episodes} | {r.wins_a / r.episodes:.3f} ({r.wins_a}) | "
                    f"{r.wins_b / r.episodes:.3f} ({r.wins_b}) | {r.only_a} | {r.only_b} | "
                    f"{r.sign_p:.3g} | {r.fisher_p:.3g} |")
    return "\n".join(rows)
