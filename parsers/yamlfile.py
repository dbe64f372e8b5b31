"""YAML with file lines: every value remembers where it was written.

PyYAML's marks are 0-based and lost once objects are built; here the node tree is walked
once, building plain Python objects and a map from key path to 1-based file line, so that a
schema error can say ``path:line``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import ParseError
from .textfile import read_text

KeyPath = tuple[Any, ...]


class Located:
    """A loaded YAML document with the line of every key path."""

    def __init__(self, path: str, data: Any, lines: dict[KeyPath, int]):
        self.path = path
        self.data = data
        self.lines = lines

    def line(self, *keys) -> int:
        """The line of the deepest known key on ``keys``."""
        for cut in range(len(keys), -1, -1):
            if tuple(keys[:cut]) in self.lines:
                return self.lines[tuple(keys[:cut])]
        return 1

    def error(self, message: str, *keys, hint: str | None = None, cls=ParseError):
        return cls(message, self.path, self.line(*keys), hint=hint)


def _build(node: yaml.Node, key: KeyPath, lines: dict[KeyPath, int], path: str):
    lines[key] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out = {}
        for k_node, v_node in node.value:
            if k_node.tag == "tag:yaml.org,2002:merge":
                raise ParseError("YAML merge keys ('<<') are not supported", path,
                                 k_node.start_mark.line + 1, hint="write the keys out")
            k = _scalar(k_node, path)
            if k in out:
                raise ParseError(f"key '{k}' is given twice", path, k_node.start_mark.line + 1)
            out[k] = _build(v_node, key + (k,), lines, path)
            lines[key + (k,)] = k_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(item, key + (i,), lines, path) for i, item in enumerate(node.value)]
    return _scalar(node, path)


def _scalar(node: yaml.Node, path: str):
    if not isinstance(node, yaml.ScalarNode):
        raise ParseError("a mapping key must be a plain value", path, node.start_mark.line + 1)
    loader = yaml.SafeLoader("")
    try:
        return loader.construct_object(node, deep=True)
    except yaml.YAMLError as exc:
        raise ParseError(f"not a valid YAML value: {exc}", path,
                         node.start_mark.line + 1) from None
    finally:
        loader.dispose()


def load(path: str | Path, text: str | None = None) -> Located:
    """Load one YAML document; syntax errors and duplicate keys name ``path:line``."""
    path = str(path)
    if text is None:
        text = read_text(path)
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        raise ParseError(f"not valid YAML: {exc.problem or exc}", path, line,
                         hint="fix the syntax at that line") from None
    except yaml.YAMLError as exc:
        raise ParseError(f"not valid YAML: {exc}", path) from None
    lines: dict[KeyPath, int] = {}
    data = None if node is None else _build(node, (), lines, path)
    return Located(path, data, lines)
