"""Word <-> id vocabulary for LTL token sequences (Transformer encoder input).

Ids: ``0`` = ``<pad>``, ``1`` = ``<unk>``, then the operator words of
:data:`dart_drake.ltl.prefix.OPERATOR_WORDS` in a fixed order, then the
proposition names sorted alphabetically, then (optionally) ``appended`` names in
the order given. The same proposition lists therefore always give the same ids, and
appending names never changes the ids of the others (the shared env vocabulary
appends the propositions of families added after the first seven, so adding a family
keeps every trained encoder's and recorded episode's token ids valid).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from dart_drake.ltl.formula import KEYWORDS, PROP_RE, Formula, propositions
from dart_drake.ltl.parser import parse
from dart_drake.ltl.prefix import OPERATOR_WORDS, tokens_tuple

PAD, UNK = "<pad>", "<unk>"
SPECIAL_WORDS: tuple[str, ...] = (PAD, UNK)
_FORMAT = "dart_drake.ltl.Vocabulary/1"


class Vocabulary:
    """Fixed vocabulary of operator words plus the given proposition names."""

    pad_id = 0
    unk_id = 1

    def __init__(self, propositions: Iterable[str] = (), appended: Iterable[str] = ()
                 ) -> None:
        props = sorted(set(propositions))
        extra = [p for p in dict.fromkeys(appended) if p not in set(props)]
        for p in (*props, *extra):
            if not isinstance(p, str) or not PROP_RE.match(p) or p in KEYWORDS:
                raise ValueError(f"propositions: invalid proposition name {p!r}")
        self._words: tuple[str, ...] = (SPECIAL_WORDS + OPERATOR_WORDS + tuple(props)
                                        + tuple(extra))
        self._num_appended = len(extra)
        self._ids = {w: i for i, w in enumerate(self._words)}

    @classmethod
    def from_propositions(cls, propositions: Iterable[str]) -> Vocabulary:
        return cls(propositions)

    @classmethod
    def from_formulas(cls, formulas: Iterable[Formula | str]) -> Vocabulary:
        """Vocabulary of every proposition occurring in ``formulas`` (Formula or text)."""
        props: set[str] = set()
        for f in formulas:
            props |= propositions(parse(f) if isinstance(f, str) else f)
        return cls(props)

    @property
    def words(self) -> tuple[str, ...]:
        return self._words

    @property
    def propositions(self) -> tuple[str, ...]:
        return self._words[len(SPECIAL_WORDS) + len(OPERATOR_WORDS):]

    def __len__(self) -> int:
        return len(self._words)

    def __contains__(self, word: object) -> bool:
        return word in self._ids

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Vocabulary) and self._words == other._words

    def __hash__(self) -> int:
        return hash(self._words)

    def __repr__(self) -> str:
        return f"Vocabulary(propositions={list(self.propositions)!r})"

    def id_of(self, word: str) -> int:
        """Id of ``word``; ``unk_id`` for words not in the vocabulary."""
        return self._ids.get(word, self.unk_id)

    def encode(self, words: Sequence[str], max_len: int) -> np.ndarray:
        """int64 ids of ``words`` padded with ``pad_id`` to ``max_len``.

        Raises ValueError if there are more than ``max_len`` words (a silently
        truncated formula would change the task).
        """
        if max_len < 1:
            raise ValueError(f"max_len must be >= 1, got {max_len}")
        if len(words) > max_len:
            raise ValueError(f"{len(words)} tokens exceed max_len={max_len}: {list(words)!r}")
        out = np.zeros(max_len, dtype=np.int64)
        get, unk = self._ids.get, self.unk_id
        for i, w in enumerate(words):
            out[i] = get(w, unk)
        return out

    def encode_formula(self, f: Formula, max_len: int) -> np.ndarray:
        return self.encode(tokens_tuple(f), max_len)

    def decode(self, ids: Iterable[int]) -> list[str]:
        """Words of ``ids``, dropping padding; raises ValueError on an out-of-range id."""
        out = []
        for i in ids:
            i = int(i)
            if i == self.pad_id:
                continue
            if not 0 <= i < len(self._words):
                raise ValueError(f"id {i} outside vocabulary of size {len(self._words)}")
            out.append(self._words[i])
        return out

    def to_dict(self) -> dict:
        out = {"format": _FORMAT, "words": list(self._words)}
        if self._num_appended:
            out["appended"] = self._num_appended  # the last words, in their given order
        return out

    @classmethod
    def from_dict(cls, data: dict) -> Vocabulary:
        if data.get("format") != _FORMAT:
            raise ValueError(f"format: expected {_FORMAT!r}, got {data.get('format')!r}")
        words = tuple(data["words"])
        fixed = SPECIAL_WORDS + OPERATOR_WORDS
        if words[: len(fixed)] != fixed:
            raise ValueError(f"words: must start with {list(fixed)!r}, got {list(words)!r}")
        n = data.get("appended", 0)
        if not isinstance(n, int) or not 0 <= n <= len(words) - len(fixed):
            raise ValueError(f"appended: must be a word count in [0, "
                             f"{len(words) - len(fixed)}], got {n!r}")
        cut = len(words) - n
        vocab = cls(words[len(fixed):cut], appended=words[cut:])
        if vocab.words != words:
            raise ValueError("words: propositions must be unique and sorted (before the "
                             "appended ones)")
        return vocab

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> Vocabulary:
        return cls.from_dict(json.loads(Path(path).read_text()))
