"""The one grammar of names (labels, .equ constants, templates, networks, layers, ports),
used by the assembler when a name is declared and by the image loader and writer.

    name     = letter_or_underscore { letter | digit | "_" | "." | "-" }   (ASCII only)
    at most MAX_NAME characters; never a reserved word.

A name may not begin with a dot (directives do) and may not read as an operand: ``lamN``,
``llmN``, ``sN``, ``rN``, ``portN`` and ``auto`` (any case) are reserved, so an operand can
never mean two things.
"""

from __future__ import annotations

import re

MAX_NAME = 64
NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*", re.ASCII)
RESERVED_RE = re.compile(r"(?:lam|llm|s|r|port)[0-9]+|auto", re.ASCII | re.IGNORECASE)
RULE = ("a letter or '_', then letters, digits, '_', '.' or '-'")


def name_problem(text: str) -> str | None:
    """Why ``text`` is not a name (None: it is one)."""
    if text.startswith("."):
        return f"{text!r} may not begin with '.' (directives do)"
    if not NAME_RE.fullmatch(text):
        return f"{text!r} is not a name ({RULE})"
    if len(text) > MAX_NAME:
        return f"{text[:20]!r}... is longer than {MAX_NAME} characters"
    if RESERVED_RE.fullmatch(text):
        return (f"{text!r} is reserved: it reads as an operand (lamN, llmN, sN, rN, portN "
                "and auto are reserved)")
    return None
