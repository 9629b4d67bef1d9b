"""sc-LTL core: formulas, parser, progression, closure/DFA, tokens, vocabulary.

Pure Python (no Drake, no torch). See docs/ltl.md for the syntax and the
finite-trace semantics adopted here.
"""

from dart_drake.ltl.dfa import Dfa, to_dfa
from dart_drake.ltl.formula import (
    EDGE_TYPES,
    FALSE,
    TRUE,
    Always,
    And,
    Const,
    Eventually,
    Formula,
    Next,
    Not,
    Or,
    Prop,
    Until,
    children,
    is_co_safe,
    propositions,
    size,
    subformulas,
)
from dart_drake.ltl.parser import LtlSyntaxError, parse
from dart_drake.ltl.prefix import OPERATOR_WORDS, from_tokens, tokens
from dart_drake.ltl.progression import (
    assignments,
    clear_caches,
    closure,
    max_token_length,
    progress,
    progress_cache_info,
    progress_uncached,
    progress_word,
)
from dart_drake.ltl.simplify import conj, disj, implies, neg, normalize
from dart_drake.ltl.task_propositions import (
    ARM_CONTACT,
    HAND_RELEASED,
    FamilyPropositions,
    family_propositions,
)
from dart_drake.ltl.tasks import INSTRUCTION_SETS, instruction_formulas, instruction_set
from dart_drake.ltl.vocabulary import Vocabulary

__all__ = [
    "ARM_CONTACT", "EDGE_TYPES", "FALSE", "HAND_RELEASED",
    "INSTRUCTION_SETS", "OPERATOR_WORDS", "TRUE",
    "Always", "And", "Const", "Dfa", "Eventually", "FamilyPropositions", "Formula",
    "LtlSyntaxError", "Next", "Not", "Or", "Prop", "Until", "Vocabulary",
    "assignments", "children", "clear_caches", "closure", "conj", "disj", "family_propositions",
    "from_tokens", "implies", "instruction_formulas", "instruction_set", "is_co_safe",
    "max_token_length", "neg",
    "normalize", "parse", "progress", "progress_cache_info", "progress_uncached",
    "progress_word", "propositions", "size", "subformulas", "to_dfa", "tokens",
]
