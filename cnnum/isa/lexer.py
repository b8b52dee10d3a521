"""Tokens of the .cnnasm language.

Comments run from ``;`` or ``#`` to the end of the line. Name tokens may start with a dot
(directives such as ``.template``; a declared name may not, see :mod:`.names`). Digits and
letters are ASCII only. Numbers are decimal (``-1``, ``0.25``, ``1e-3``) or
hexadecimal integers (``0x1F``). Strings are double-quoted, on one line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

NAME, NUMBER, STRING, PUNCT, NEWLINE, EOF = "name", "number", "string", "punct", "newline", "eof"

_TOKEN = re.compile(r"""
    (?P<space>[ \t\r\f\v]+)
  | (?P<comment>[;\#][^\n]*)
  | (?P<newline>\n)
  | (?P<number>[-+]?(?:0[xX][0-9a-fA-F]+|(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(?![\w.]))
  | (?P<name>\.?[A-Za-z_][A-Za-z0-9_.\-]*)
  | (?P<string>"[^"\n]*")
  | (?P<punct><-|[,:\[\]=+*()])
""", re.VERBOSE | re.ASCII)   # ASCII: '٣' is not a digit here, nor 'é' a letter


@dataclass(frozen=True)
class Token:
    kind: str
    text: str
    line: int
    col: int

    @property
    def value(self):
        """A number token's value (int for integers and hex, float otherwise)."""
        return parse_number(self.text)

    def __str__(self) -> str:
        text = self.text if len(self.text) <= 40 else self.text[:37] + "..."
        return {NEWLINE: "end of line", EOF: "end of file"}.get(self.kind, repr(text))


INT_LIMIT = 1 << 63   # larger integers read as infinity (and are then out of every range)


def parse_number(text: str):
    t = text.lower()
    sign = -1 if t.startswith("-") else 1
    body = t.lstrip("+-")
    if body.startswith("0x") or re.fullmatch(r"\d+", body):
        if len(body) > 40:
            return sign * float("inf")
        value = int(body, 16) if body.startswith("0x") else int(body)
        return sign * value if value < INT_LIMIT else sign * float("inf")
    return float(t)


def tokenize(text: str, diagnostics) -> list[Token]:
    """All tokens of ``text``; unreadable characters are reported and skipped."""
    tokens: list[Token] = []
    line, line_start, pos = 1, 0, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            ch = text[pos]
            diagnostics.error(line, pos - line_start + 1, f"unexpected character {ch!r}; "
                              "expected a name, a number, a string or one of , : [ ] = + <-")
            pos += 1
            continue
        kind = m.lastgroup
        if kind == "newline":
            tokens.append(Token(NEWLINE, "\n", line, pos - line_start + 1))
            line += 1
            line_start = m.end()
        elif kind not in ("space", "comment"):
            tokens.append(Token(kind, m.group(), line, pos - line_start + 1))
        pos = m.end()
    tokens.append(Token(NEWLINE, "\n", line, pos - line_start + 1))
    tokens.append(Token(EOF, "", line, pos - line_start + 1))
    return tokens
