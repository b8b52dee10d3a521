"""Assembler diagnostics: where (file:line:col), what, and the source line with a caret."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import AssemblyError


@dataclass(frozen=True)
class Diagnostic:
    file: str
    line: int
    col: int          # 1-based
    message: str
    source: str = ""  # the source line, without its newline

    def render(self, short: bool = False) -> str:
        head = f"{self.file}:{self.line}:{self.col}: error: {self.message}"
        if short or not self.source:
            return head
        text = "".join(c if c.isprintable() else "?" for c in self.source.expandtabs(1))
        return f"{head}\n    {text}\n    {' ' * (self.col - 1)}^"


class Collector:
    """Gathers every diagnostic of one file; :meth:`raise_if_any` stops the assembly."""

    def __init__(self, file: str, text: str):
        self.file = file
        self.lines = text.split("\n")
        self.items: list[Diagnostic] = []

    def error(self, line: int, col: int, message: str) -> None:
        source = self.lines[line - 1] if 0 < line <= len(self.lines) else ""
        self.items.append(Diagnostic(self.file, line, max(1, col), message, source))

    def at(self, token, message: str) -> None:
        self.error(token.line, token.col, message)

    def raise_if_any(self) -> None:
        if self.items:
            items = sorted(self.items, key=lambda d: (d.line, d.col))
            raise AssemblyError(items, file=self.file)
