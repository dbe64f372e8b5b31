"""YAML with file lines: every value remembers where it was written.

PyYAML's marks are 0-based and lost once objects are built; here the node tree is walked
once, building plain Python objects and a map from key path to 1-based file line, so that a
schema error can say ``path:line``.
"""
from __future__ import annotations

import datetime
import re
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


#: Nesting deeper than this is refused before the document is composed (PyYAML's composer
#: recurses once per level), and a document that builds more values than MAX_VALUES (an
#: alias bomb: nine aliases of nine aliases ... expand to billions) is refused while built.
MAX_DEPTH = 64
MAX_VALUES = 200_000


def _check_expansion(root: yaml.Node, path: str) -> None:
    """Refuse a document whose aliases expand to more than MAX_VALUES values, or refer to
    themselves, before anything is built (the node graph is shared, so this is cheap)."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(node: yaml.Node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise ParseError("an alias refers to the value it is part of", path,
                             node.start_mark.line + 1,
                             hint="write the values out instead of the alias")
        active.add(key)
        n = 1
        if isinstance(node, yaml.MappingNode):
            n += sum(size(k) + size(v) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            n += sum(size(item) for item in node.value)
        active.discard(key)
        if n > MAX_VALUES:
            raise ParseError(f"the document expands to more than {MAX_VALUES:,} values "
                             "(aliases of aliases?)", path, node.start_mark.line + 1,
                             hint="write the values out instead of repeating aliases")
        sizes[key] = n
        return n
    size(root)


_DEEP_FLOW = re.compile(r"(?:[\[{]\s*(?:[^\s\[\]{},:#'\"]+\s*:\s*)?){%d}" % (MAX_DEPTH + 1))


def _check_events(text: str, path: str) -> None:
    """Refuse nesting beyond MAX_DEPTH from the event stream (no recursion involved); a
    run of opening brackets is caught first by a scan of the text (PyYAML's scanner is
    slow on those)."""
    deep = _DEEP_FLOW.search(text)
    if deep:
        raise ParseError(f"values nested more than {MAX_DEPTH} levels deep", path,
                         text.count("\n", 0, deep.start()) + 1,
                         hint="a vehicle file never nests that deep: repair it")
    depth = 0
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                raise ParseError(f"values nested more than {MAX_DEPTH} levels deep", path,
                                 event.start_mark.line + 1,
                                 hint="a vehicle file never nests that deep: repair it")
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


def _build(node: yaml.Node, key: KeyPath, lines: dict[KeyPath, int], path: str,
           loader: yaml.SafeLoader):
    lines[key] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out = {}
        for k_node, v_node in node.value:
            if k_node.tag == "tag:yaml.org,2002:merge":
                raise ParseError("YAML merge keys ('<<') are not supported", path,
                                 k_node.start_mark.line + 1, hint="write the keys out")
            k = _scalar(k_node, path, loader)
            if k in out:
                raise ParseError(f"key '{k}' is given twice", path, k_node.start_mark.line + 1)
            out[k] = _build(v_node, key + (k,), lines, path, loader)
            lines[key + (k,)] = k_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(item, key + (i,), lines, path, loader)
                for i, item in enumerate(node.value)]
    return _scalar(node, path, loader)


def _scalar(node: yaml.Node, path: str, loader: yaml.SafeLoader):
    if not isinstance(node, yaml.ScalarNode):
        raise ParseError("a mapping key must be a plain value", path, node.start_mark.line + 1)
    try:
        value = loader.construct_object(node, deep=True)
    except (yaml.YAMLError, ValueError, OverflowError) as exc:
        raise ParseError(f"not a valid YAML value: {str(exc)[:200]}", path,
                         node.start_mark.line + 1) from None
    if isinstance(value, (datetime.date, datetime.datetime)):
        return value.isoformat()            # a date is text to every auvmodel file
    if not isinstance(value, (str, int, float, bool, type(None))):
        raise ParseError(f"a {type(value).__name__} value ({node.tag}) has no place in an "
                         "auvmodel file", path, node.start_mark.line + 1,
                         hint="write a number or a quoted text")
    return value


def load(path: str | Path, text: str | None = None) -> Located:
    """Load one YAML document; syntax errors and duplicate keys name ``path:line``."""
    path = str(path)
    if text is None:
        text = read_text(path)
    try:
        _check_events(text, path)
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        raise ParseError(f"not valid YAML: {exc.problem or exc}", path, line,
                         hint="fix the syntax at that line") from None
    except yaml.YAMLError as exc:
        raise ParseError(f"not valid YAML: {exc}", path) from None
    except RecursionError:
        raise ParseError("values nested too deeply", path,
                         hint="a vehicle file never nests that deep: repair it") from None
    lines: dict[KeyPath, int] = {}
    if node is None:
        return Located(path, None, lines)
    _check_expansion(node, path)
    loader = yaml.SafeLoader("")
    try:
        data = _build(node, (), lines, path, loader)
    finally:
        loader.dispose()
    return Located(path, data, lines)
