"""Tokenizer and S-expression reader: plan text -> a tree of atoms and lists.

This is the context-free layer of the plan language. It knows parentheses, numbers,
symbols, keywords and ``;`` comments, and nothing about plans; ``parser.py`` turns
the tree into the typed AST. Every atom and list keeps its source location, and a
list also the location of its closing parenthesis, so that "missing argument"
errors can point at the ``)`` where the argument was expected.
"""

from __future__ import annotations

import bisect
import enum
import math
import re
from dataclasses import dataclass

from psp_ros.plans.errors import PlanError, SourceLoc

#: Deeper nesting than this is rejected (keeps the recursive builder far from
#: Python's recursion limit; real plans nest fewer than 10 levels).
MAX_DEPTH = 64

_TOKEN_RE = re.compile(
    r"(?P<ws>\s+)|(?P<comment>;[^\n]*)|(?P<lp>\()|(?P<rp>\))|(?P<atom>[^\s();]+)"
)
_NUMBER_RE = re.compile(
    r"[+-]?(?:\d+(?P<frac>\.\d*)?|(?P<lead>\.\d+))(?P<exp>[eE][+-]?\d+)?", re.ASCII
)
_KEYWORD_RE = re.compile(r":[A-Za-z_][A-Za-z0-9_]*")
_SYMBOL_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*|[<>]=?")


class TokenKind(enum.Enum):
    LPAREN = "'('"
    RPAREN = "')'"
    NUMBER = "number"
    SYMBOL = "symbol"
    KEYWORD = "keyword"
    EOF = "end of file"


@dataclass(frozen=True, slots=True)
class Token:
    kind: TokenKind
    text: str
    loc: SourceLoc
    value: float = 0.0  # NUMBER only
    is_int: bool = False  # NUMBER written without a fraction or exponent

    def describe(self) -> str:
        """How error messages name this token: ``symbol 'x'``, ``number 3``, ``')'``."""
        if self.kind is TokenKind.NUMBER:
            return f"number {self.text}"
        if self.kind in (TokenKind.SYMBOL, TokenKind.KEYWORD):
            return f"{self.kind.value} {self.text!r}"
        return self.kind.value


def tokenize(text: str, file: str = "<string>") -> list[Token]:
    """Split ``text`` into tokens (comments and whitespace dropped), ending with EOF."""
    newlines = [i for i, ch in enumerate(text) if ch == "\n"]

    def loc_of(offset: int) -> SourceLoc:
        line = bisect.bisect_left(newlines, offset)
        start = newlines[line - 1] + 1 if line else 0
        return SourceLoc(file, line + 1, offset - start + 1)

    tokens: list[Token] = []
    for match in _TOKEN_RE.finditer(text):
        group = match.lastgroup
        if group in ("ws", "comment"):
            continue
        loc = loc_of(match.start())
        word = match.group()
        if group == "lp":
            tokens.append(Token(TokenKind.LPAREN, word, loc))
        elif group == "rp":
            tokens.append(Token(TokenKind.RPAREN, word, loc))
        else:
            tokens.append(_atom(word, loc))
    tokens.append(Token(TokenKind.EOF, "", loc_of(len(text))))
    return tokens


def _atom(word: str, loc: SourceLoc) -> Token:
    number = _NUMBER_RE.fullmatch(word)
    if number:
        value = float(word)
        if not math.isfinite(value):
            raise PlanError(f"number {word} is out of range", loc)
        is_int = not (number.group("frac") or number.group("lead") or number.group("exp"))
        return Token(TokenKind.NUMBER, word, loc, value, is_int)
    if _KEYWORD_RE.fullmatch(word):
        return Token(TokenKind.KEYWORD, word, loc)
    if _SYMBOL_RE.fullmatch(word):
        return Token(TokenKind.SYMBOL, word, loc)
    raise PlanError(
        f"expected a number, a symbol (letters, digits, '_', '-') or a :keyword, "
        f"found {word!r}",
        loc,
    )


@dataclass(frozen=True, slots=True)
class SAtom:
    token: Token

    @property
    def loc(self) -> SourceLoc:
        return self.token.loc

    def describe(self) -> str:
        return self.token.describe()


@dataclass(frozen=True, slots=True)
class SList:
    items: tuple[SExpr, ...]
    loc: SourceLoc  # the '('
    end: SourceLoc  # the ')'

    @property
    def head(self) -> Token | None:
        """The first item's token if it is an atom (the form's name), else None."""
        first = self.items[0] if self.items else None
        return first.token if isinstance(first, SAtom) else None

    def describe(self) -> str:
        head = self.head
        if not self.items:
            return "'()'"
        return f"'({head.text} ...)'" if head is not None else "a list '((...) ...)'"


SExpr = SAtom | SList


def read(text: str, file: str = "<string>") -> list[SExpr]:
    """Read every top-level S-expression of ``text``."""
    tokens = tokenize(text, file)
    top: list[SExpr] = []
    # Explicit stack instead of recursion: random input cannot blow the C stack.
    stack: list[tuple[Token, list[SExpr]]] = []
    for tok in tokens:
        if tok.kind is TokenKind.LPAREN:
            if len(stack) >= MAX_DEPTH:
                raise PlanError(f"expected at most {MAX_DEPTH} nested lists, found more", tok.loc)
            stack.append((tok, []))
        elif tok.kind is TokenKind.RPAREN:
            if not stack:
                raise PlanError("expected '(' or end of file, found ')'", tok.loc)
            opener, items = stack.pop()
            node = SList(tuple(items), opener.loc, tok.loc)
            (stack[-1][1] if stack else top).append(node)
        elif tok.kind is TokenKind.EOF:
            if stack:
                opener = stack[-1][0]
                where = f"{opener.loc.line}:{opener.loc.column}"
                raise PlanError(f"expected ')' to close the '(' at {where}, found end of file",
                                tok.loc)
        else:
            (stack[-1][1] if stack else top).append(SAtom(tok))
    return top
