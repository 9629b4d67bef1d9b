"""Recursive-descent parser for the LTL syntax printed by ``str(formula)``.

Grammar (precedence unary > ``U`` > ``&`` > ``|``; ``U`` right-associative)::

    or      := and ('|' and)*
    and     := until ('&' until)*
    until   := unary ('U' until)?
    unary   := ('!' | 'X' | 'F' | 'G') unary | primary
    primary := PROP | 'true' | 'false' | '(' or ')'
    PROP    := [a-z][a-z0-9_]*

A chain ``a & b & c`` becomes one n-ary ``And``; a parenthesised operand stays
a separate node, so ``parse(str(f)) == f`` for every AST ``f``. The parser does
not simplify (``parse("a & a")`` is ``And((a, a))``).

Nesting limit: every unary operator, parenthesised group and ``U`` right-hand side
opens one nesting level; text nested deeper than :data:`MAX_NESTING_DEPTH` levels
raises :class:`LtlSyntaxError` (with ``depth`` set) instead of exhausting Python's
recursion limit here or in the recursive passes over the AST (progression,
normalization, printing). Flat chains (``a & b & c ...``) do not nest.
"""

from __future__ import annotations

from dart_drake.ltl.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Eventually,
    Formula,
    Next,
    Not,
    Or,
    Prop,
    Until,
)

END = "<end of input>"
#: Deepest nesting the parser accepts (see :func:`nesting_depth`). The committed
#: instructions nest at most 12 levels (tests/ltl/test_ltl_parser.py checks every
#: instruction set); 100 leaves room for much longer task chains and keeps a formula at
#: the limit well inside Python's default recursion limit (1000 frames) in every
#: recursive pass (parsing a parenthesised level takes 5 frames).
MAX_NESTING_DEPTH = 100
_SINGLE = "!&|()XFGU"
_UNARY = {"!": Not, "X": Next, "F": Eventually, "G": Always}


class LtlSyntaxError(ValueError):
    """Malformed LTL text; ``position`` (0-based character index) and ``token``;
    ``depth``: the nesting level reached when the text nests deeper than
    :data:`MAX_NESTING_DEPTH` (else None)."""

    def __init__(self, message: str, position: int, token: str, text: str,
                 depth: int | None = None) -> None:
        self.position = position
        self.token = token
        self.text = text
        self.depth = depth
        super().__init__(
            f"{message} at position {position} (token {token!r}) in {text!r}"
        )


def _tokenize(text: str) -> list[tuple[str, int]]:
    out: list[tuple[str, int]] = []
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch.isspace():
            i += 1
        elif ch in _SINGLE:
            out.append((ch, i))
            i += 1
        elif "a" <= ch <= "z":
            j = i + 1
            while j < n and (("a" <= text[j] <= "z") or ("0" <= text[j] <= "9") or text[j] == "_"):
                j += 1
            out.append((text[i:j], i))
            i = j
        else:
            raise LtlSyntaxError(f"unexpected character {ch!r}", i, ch, text)
    out.append((END, n))
    return out


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = _tokenize(text)
        self.i = 0
        self.depth = 0
        self.max_depth = 0

    def peek(self) -> str:
        return self.toks[self.i][0]

    def error(self, message: str) -> LtlSyntaxError:
        tok, pos = self.toks[self.i]
        return LtlSyntaxError(message, pos, tok, self.text)

    def take(self) -> str:
        tok = self.toks[self.i][0]
        self.i += 1
        return tok

    def open_level(self) -> None:
        """Take the current token (an operator or '(') and enter the level it opens."""
        tok, pos = self.toks[self.i]
        self.i += 1
        self.depth += 1
        self.max_depth = max(self.max_depth, self.depth)
        if self.depth > MAX_NESTING_DEPTH:
            raise LtlSyntaxError(f"formula nested {self.depth} levels deep, more than "
                                 f"MAX_NESTING_DEPTH = {MAX_NESTING_DEPTH}", pos, tok,
                                 self.text, depth=self.depth)

    def parse(self) -> Formula:
        if self.peek() == END:
            raise self.error("empty formula")
        f = self.parse_or()
        if self.peek() != END:
            raise self.error("expected an operator or end of input")
        return f

    def parse_or(self) -> Formula:
        args = [self.parse_and()]
        while self.peek() == "|":
            self.take()
            args.append(self.parse_and())
        return args[0] if len(args) == 1 else Or(tuple(args))

    def parse_and(self) -> Formula:
        args = [self.parse_until()]
        while self.peek() == "&":
            self.take()
            args.append(self.parse_until())
        return args[0] if len(args) == 1 else And(tuple(args))

    def parse_until(self) -> Formula:
        lhs = self.parse_unary()
        if self.peek() == "U":
            self.open_level()
            f = Until(lhs, self.parse_until())
            self.depth -= 1
            return f
        return lhs

    def parse_unary(self) -> Formula:
        tok = self.peek()
        if tok in _UNARY:
            self.open_level()
            f = _UNARY[tok](self.parse_unary())
            self.depth -= 1
            return f
        return self.parse_primary()

    def parse_primary(self) -> Formula:
        tok = self.peek()
        if tok == "(":
            self.open_level()
            f = self.parse_or()
            if self.peek() != ")":
                raise self.error("expected ')'")
            self.take()
            self.depth -= 1
            return f
        if tok == "true":
            self.take()
            return TRUE
        if tok == "false":
            self.take()
            return FALSE
        if "a" <= tok[0] <= "z":
            self.take()
            return Prop(tok)
        raise self.error("expected a proposition, constant, unary operator or '('")


def parse(text: str) -> Formula:
    """Parse ``text`` into a :class:`Formula`; raises :class:`LtlSyntaxError` (also for
    text nested deeper than :data:`MAX_NESTING_DEPTH`)."""
    if not isinstance(text, str):
        raise TypeError(f"parse() expects a str, got {type(text).__name__}")
    return _Parser(text).parse()


def nesting_depth(text: str) -> int:
    """The deepest nesting level of ``text`` (unary operators, parenthesised groups and
    ``U`` right-hand sides each open one): 0 for ``a & b``, 3 for ``F (a & X b)``.
    Raises :class:`LtlSyntaxError` like :func:`parse`, beyond :data:`MAX_NESTING_DEPTH`
    too."""
    if not isinstance(text, str):
        raise TypeError(f"nesting_depth() expects a str, got {type(text).__name__}")
    p = _Parser(text)
    p.parse()
    return p.max_depth
