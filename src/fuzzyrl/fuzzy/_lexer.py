"""Tokenizer shared by the rule-text parser and the FCL reader; every token knows its place.

Tokens are identifiers, numbers (``-1``, ``0.5``, ``2e-3``) and the punctuation
``:= : ; ( ) , ..``.  Comments ``(* ... *)``, ``/* ... */`` and ``// ...`` are skipped.
Errors are :class:`FuzzySyntaxError` (or the subclass the caller passes) carrying the
1-based line and column, what was expected and, once known, the file (``path:line:column``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from fuzzyrl.errors import FuzzyRLError

__all__ = ["FuzzySyntaxError", "Token", "TokenStream", "tokenize"]


class FuzzySyntaxError(FuzzyRLError, ValueError):
    """Text (a rule or an FCL file) that does not parse; knows where and what was expected.

    The message reads ``path:line:column: reason`` when the text came from a file
    (``source``), ``line L, column C: reason`` otherwise."""

    def __init__(self, message: str, line: int, column: int, expected: str = "", source: str | None = None) -> None:
        self.line = line
        self.column = column
        self.expected = expected
        self.reason = message
        self.source = source
        where = f"{source}:{line}:{column}" if source else f"line {line}, column {column}"
        super().__init__(f"{where}: {message}")

    def at(self, source: str) -> FuzzySyntaxError:
        """The same error, naming the file (or other source) the text came from."""
        return type(self)(self.reason, self.line, self.column, self.expected, source)


@dataclass(frozen=True)
class Token:
    """One token: ``kind`` is ``ident``, ``number``, ``op`` or ``eof``."""

    kind: str
    text: str
    line: int
    column: int

    def describe(self) -> str:
        """How the token reads in an error message."""
        return "end of input" if self.kind == "eof" else repr(self.text)


_TOKEN = re.compile(
    r"""
    (?P<ws>[ \t\r\f\v]+|\n)
  | (?P<comment>\(\*.*?\*\)|/\*.*?\*/|//[^\n]*)
  | (?P<number>[+-]?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>:=|\.\.|[:;(),])
    """,
    re.VERBOSE | re.DOTALL,
)


def tokenize(text: str, error: type[FuzzySyntaxError] = FuzzySyntaxError) -> list[Token]:
    """Split ``text`` into tokens ending with an ``eof`` token; raise ``error`` on junk."""
    out: list[Token] = []
    pos, line, col = 0, 1, 1
    n = len(text)
    while pos < n:
        opener = text[pos:pos + 2]
        if opener in ("(*", "/*"):
            close = "*)" if opener == "(*" else "*/"
            if text.find(close, pos + 2) < 0:
                raise error(f"unclosed comment opened at line {line}, column {col}", line, col, repr(close))
        m = _TOKEN.match(text, pos)
        if m is None:
            raise error(f"unexpected character {text[pos]!r}", line, col, "a token")
        kind = m.lastgroup or ""
        s = m.group()
        if kind in ("number", "ident", "op"):
            out.append(Token(kind, s, line, col))
        nl = s.count("\n")
        if nl:
            line += nl
            col = len(s) - s.rfind("\n")
        else:
            col += len(s)
        pos = m.end()
    out.append(Token("eof", "", line, col))
    return out


class TokenStream:
    """A cursor over tokens with ``expect``-style helpers raising ``error``."""

    def __init__(self, tokens: list[Token], error: type[FuzzySyntaxError] = FuzzySyntaxError):
        self.tokens = tokens
        self.pos = 0
        self.error = error

    def peek(self, ahead: int = 0) -> Token:
        """The token ``ahead`` places from the cursor (``eof`` past the end)."""
        i = min(self.pos + ahead, len(self.tokens) - 1)
        return self.tokens[i]

    def next(self) -> Token:
        """Consume and return the current token."""
        tok = self.peek()
        if tok.kind != "eof":
            self.pos += 1
        return tok

    def fail(self, expected: str, tok: Token | None = None) -> FuzzySyntaxError:
        """An error at ``tok`` (default: the current token) saying what was expected."""
        tok = tok or self.peek()
        return self.error(f"expected {expected}, found {tok.describe()}", tok.line, tok.column,
                          expected)

    def is_word(self, *words: str, ahead: int = 0) -> bool:
        """Whether the token ``ahead`` is one of the keywords ``words`` (case-insensitive)."""
        tok = self.peek(ahead)
        return tok.kind == "ident" and tok.text.upper() in words

    def is_op(self, op: str) -> bool:
        """Whether the current token is punctuation ``op``."""
        tok = self.peek()
        return tok.kind == "op" and tok.text == op

    def word(self, *words: str) -> Token:
        """Consume one of the keywords ``words`` or raise."""
        if not self.is_word(*words):
            raise self.fail(" or ".join(words))
        return self.next()

    def op(self, op: str) -> Token:
        """Consume punctuation ``op`` or raise."""
        if not self.is_op(op):
            raise self.fail(repr(op))
        return self.next()

    def ident(self, what: str = "a name") -> Token:
        """Consume an identifier or raise."""
        if self.peek().kind != "ident":
            raise self.fail(what)
        return self.next()

    def number(self, what: str = "a number") -> float:
        """Consume a number and return it as a float, or raise."""
        tok = self.peek()
        if tok.kind != "number":
            raise self.fail(what)
        self.next()
        value = float(tok.text)
        if value != value or value in (float("inf"), float("-inf")):
            raise self.error(f"number {tok.text!r} is not finite", tok.line, tok.column, what)
        return value
