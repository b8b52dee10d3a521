"""YAML reading that remembers where each value came from, for errors that name a line.

``load(path)`` returns a :class:`Located` document: plain Python data plus the line of
every key, so a validator can say ``chips/ace16k.yaml:12: analog.noise: must be >= 0``.
"""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .errors import CnnumError


@dataclass
class Located:
    data: object
    file: str
    lines: dict = field(default_factory=dict)  # key path (tuple) -> 1-based line

    def line(self, *path) -> int | None:
        """The line of the deepest known key along ``path``."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def error(self, cls, message: str, *path) -> CnnumError:
        return cls(message, file=self.file, line=self.line(*path),
                   field=".".join(str(p) for p in path) or None)


class _Loader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys instead of silently keeping the last."""


# Values a document may expand to once aliases are followed: far above any bundled file
# (the template library is a few thousand), far below what an alias bomb asks for.
MAX_VALUES = 1_000_000


def _check_expansion(root, file, error_cls) -> None:
    """Refuse recursive aliases and documents whose aliases expand past MAX_VALUES,
    counting each shared node once (linear in the document, whatever it expands to)."""
    sizes: dict[int, int] = {}
    active: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        children = _children(node)
        if done:
            active.discard(key)
            size = 1 + sum(sizes[id(c)] for c in children)
            if size > MAX_VALUES:
                raise error_cls(f"aliases expand to more than {MAX_VALUES:,} values (an alias "
                                "bomb?)", file=file, line=node.start_mark.line + 1)
            sizes[key] = size
            continue
        if key in sizes:
            continue
        if key in active:
            raise error_cls("an alias refers to itself (a recursive structure)", file=file,
                            line=node.start_mark.line + 1)
        active.add(key)
        stack.append((node, True))
        for child in children:
            if id(child) in active:
                raise error_cls("an alias refers to itself (a recursive structure)",
                                file=file, line=child.start_mark.line + 1)
            if id(child) not in sizes:
                stack.append((child, False))


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _convert(node, path, lines, file, error_cls, loader):
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        out = {}
        for key_node, value_node in node.value:
            key = key_node.value
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag.endswith(":int"):
                key = int(key)
            if key in out:
                raise error_cls(f"duplicate key {key!r}", file=file,
                                line=key_node.start_mark.line + 1,
                                field=".".join(str(p) for p in path + (key,)))
            lines[path + (key,)] = key_node.start_mark.line + 1
            out[key] = _convert(value_node, path + (key,), lines, file, error_cls, loader)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(v, path + (i,), lines, file, error_cls, loader)
                for i, v in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


def loads(text: str, file: str = "<string>", error_cls=CnnumError) -> Located:
    # Parsed documents are remembered by (text, file name): a walk reads its chip profile
    # several times and a sweep reads the same files for every run, and the pure-Python
    # parser takes ~10 ms a file. Keyed on the text itself, so an edited file is parsed
    # again; each caller gets its own deep copy; a document that fails raises every time.
    return copy.deepcopy(_parse(text, file, error_cls))


@functools.lru_cache(maxsize=64)
def _parse(text: str, file: str, error_cls) -> Located:
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise error_cls(f"not valid YAML: {problem}", file=file, line=line) from None
    if node is not None:
        _check_expansion(node, file, error_cls)
    lines: dict = {}
    data = None if node is None else _convert(node, (), lines, file, error_cls, _Loader(""))
    return Located(data, file, lines)


def load(path, error_cls=CnnumError) -> Located:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error_cls(f"cannot read: {exc.strerror if isinstance(exc, OSError) else exc}",
                        file=str(path)) from None
    return loads(text, str(path), error_cls)
