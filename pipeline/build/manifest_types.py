"""The value types of the manifest schema and the walk that checks a document against it.

Each type checks one YAML value at a key path and returns it normalised (numbers as
``float``); every refusal is a :class:`ParseError` at the value's own line.  A
:class:`Section` is a mapping of :class:`Key` rows: unknown keys are refused with the
allowed ones and a did-you-mean, missing required keys are named at the line of their
parent, defaults are filled in.  ``manifest_schema`` holds the table built from these.
"""
from __future__ import annotations

import copy
import difflib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from auvmodel.parsers import schema
from auvmodel.parsers.yamlfile import Located

# words people write for a key the manifest spells otherwise (difflib cannot see these)
SYNONYMS = {"centre_of_gravity": "cg", "center_of_gravity": "cg", "r_g": "cg", "cog": "cg",
            "centre_of_buoyancy": "cb", "center_of_buoyancy": "cb", "r_b": "cb", "cob": "cb",
            "density": "rho", "gravity": "g", "moments": "inertia", "displacement": "volume",
            "path": "file", "name": "source", "weights": "weight"}


def label(keys) -> str:
    """``('damping', 3, 'weight')`` → ``damping[3].weight``; ``()`` → ``the manifest``."""
    out = ""
    for k in keys:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out or "the manifest"


class Type:
    """One kind of value; ``text`` is what ``--schema`` prints in the type column."""
    text = "value"

    def check(self, doc: Located, value: Any, keys: tuple) -> Any:
        return value


@dataclass(frozen=True)
class Num(Type):
    minimum: str = ""                   # "" | "> 0" | ">= 0"

    @property
    def text(self) -> str:
        return f"number {self.minimum}".strip()

    def check(self, doc, value, keys):
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            raise doc.error(f"{label(keys)} must be a finite number, not {value!r}", *keys)
        if (self.minimum == "> 0" and value <= 0) or (self.minimum == ">= 0" and value < 0):
            raise doc.error(f"{label(keys)} must be {self.minimum}, not {value!r}", *keys)
        return float(value)


@dataclass(frozen=True)
class Int(Type):
    text = "integer >= 1"

    def check(self, doc, value, keys):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise doc.error(f"{label(keys)} must be a whole number >= 1, not {value!r}", *keys)
        return value


@dataclass(frozen=True)
class Bool(Type):
    text = "true | false"

    def check(self, doc, value, keys):
        if not isinstance(value, bool):
            raise doc.error(f"{label(keys)} must be true or false, not {value!r}", *keys)
        return value


@dataclass(frozen=True)
class Str(Type):
    what: str = "text"

    @property
    def text(self) -> str:
        return self.what

    def check(self, doc, value, keys):
        if not isinstance(value, str) or not value.strip():
            raise doc.error(f"{label(keys)} must be {self.what}, not {value!r}", *keys,
                            hint="quote it if YAML read it as another type")
        return value


@dataclass(frozen=True)
class Choice(Type):
    values: tuple[str, ...]

    @property
    def text(self) -> str:
        return " | ".join(self.values)

    def check(self, doc, value, keys):
        if value not in self.values:
            raise doc.error(f"{label(keys)} must be one of {', '.join(self.values)}, "
                            f"not {value!r}", *keys, hint=_close(value, self.values))
        return value


@dataclass(frozen=True)
class Dof(Type):
    text = "DOF (surge .. yaw)"

    def check(self, doc, value, keys):
        return schema.dof(doc, value, *keys)


@dataclass(frozen=True)
class Vec(Type):
    n: int
    names: str                          # "x, y, z" or "low, high"
    item: Num = Num()
    ordered: bool = False               # low < high

    @property
    def text(self) -> str:
        return f"[{self.names}]" + (self.item.minimum and f" {self.item.minimum}")

    def check(self, doc, value, keys):
        if not isinstance(value, list) or len(value) != self.n:
            raise doc.error(f"{label(keys)} must be a list of {self.n} numbers "
                            f"[{self.names}], not {value!r}", *keys)
        out = [self.item.check(doc, v, keys + (i,)) for i, v in enumerate(value)]
        if self.ordered and not out[0] < out[1]:
            raise doc.error(f"{label(keys)} [{out[0]:g}, {out[1]:g}] is empty or reversed",
                            *keys, hint=f"give [{self.names}] with {self.names.replace(', ', ' < ')}")
        return out


@dataclass(frozen=True)
class ListOf(Type):
    item: Type

    @property
    def text(self) -> str:
        return f"list of {self.item.text}"

    def check(self, doc, value, keys):
        if not isinstance(value, list):
            raise doc.error(f"{label(keys)} must be a list, not {value!r}", *keys)
        return [self.item.check(doc, v, keys + (i,)) for i, v in enumerate(value)]


@dataclass(frozen=True)
class DofMap(Type):
    item: Type

    @property
    def text(self) -> str:
        return f"{{DOF: {self.item.text}}}"

    def check(self, doc, value, keys):
        if not isinstance(value, dict):
            raise doc.error(f"{label(keys)} must be a mapping DOF: value, not {value!r}", *keys)
        return {schema.dof(doc, k, *keys, k): self.item.check(doc, v, keys + (k,))
                for k, v in value.items()}


@dataclass(frozen=True)
class Units(Type):
    text = "si | {COLUMN: UNIT}"

    def check(self, doc, value, keys):
        if isinstance(value, str) and value.strip():
            return value
        if isinstance(value, dict) and value and all(
                isinstance(k, str) and isinstance(v, str) and v.strip() for k, v in value.items()):
            return dict(value)
        raise doc.error(f"{label(keys)} must be 'si' or a mapping COLUMN: UNIT, not {value!r}",
                        *keys)


@dataclass(frozen=True)
class Key:
    """One row of the schema: what ``--schema`` prints and what the check enforces."""
    name: str
    type: Type
    meaning: str
    unit: str = ""
    required: bool = False
    default: Any = None                 # filled in when the key is absent
    shown: str | None = None            # the default as printed, when not a value

    @property
    def default_text(self) -> str:
        if self.shown is not None:
            return self.shown
        if self.default is None:
            return "-"
        if isinstance(self.default, bool):
            return str(self.default).lower()
        return str(self.default)


@dataclass(frozen=True)
class Section(Type):
    """A mapping of keys; ``check_all(doc, raw, out, keys)`` runs the cross-key rules."""
    name: str                           # as printed: "rigid_body", "damping[] (pool)"
    keys: tuple[Key, ...]
    meaning: str = ""
    check_all: Callable | None = None
    command: str = ""                   # the CLI command whose options these keys are
    flags: dict[str, str] = field(default_factory=dict)   # CLI wording → manifest wording

    @property
    def text(self) -> str:
        return "mapping"

    @property
    def allowed(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys)

    def check(self, doc, value, keys, others: tuple = ()):
        if not isinstance(value, dict):
            raise doc.error(f"{label(keys)} must be a mapping, not {value!r}", *keys)
        by_name = {k.name: k for k in self.keys}
        for k in value:
            if k not in by_name:
                raise unknown_key(doc, k, keys, self, others)
        out = {}
        for key in self.keys:
            v = value.get(key.name)
            if v is None:
                if key.required and key.name in value:
                    raise doc.error(f"{label(keys + (key.name,))} has no value", *keys, key.name,
                                    hint=f"give {key.meaning}")
                if key.required:
                    raise doc.error(f"missing key '{key.name}' in {label(keys)}", *keys,
                                    hint=f"add `{key.name}:` ({key.meaning})")
                if key.default is not None:
                    out[key.name] = copy.deepcopy(key.default)
                continue
            out[key.name] = key.type.check(doc, v, keys + (key.name,))
        if self.check_all is not None:
            self.check_all(doc, value, out, keys)
        return out


@dataclass(frozen=True)
class Sources(Type):
    """A list of sources; each is of the kind whose key it carries (``file:``, ``pool:``)."""
    kinds: tuple[Section, ...]          # the first key of each is its kind key

    @property
    def text(self) -> str:
        return "list of sources"

    def kind_of(self, item: dict) -> Section | None:
        found = [s for s in self.kinds if s.keys[0].name in item]
        return found[0] if len(found) == 1 else None

    def check(self, doc, value, keys):
        if not isinstance(value, list):
            raise doc.error(f"{label(keys)} must be a list of sources, not {value!r}", *keys,
                            hint="one `- {...}` line per source")
        out = []
        for i, item in enumerate(value):
            where = keys + (i,)
            if not isinstance(item, dict):
                raise doc.error(f"{label(where)} must be a mapping, not {item!r}", *where)
            kinds = [s for s in self.kinds if s.keys[0].name in item]
            names = " or ".join(f"`{s.keys[0].name}:`" for s in self.kinds)
            if len(kinds) > 1:
                raise doc.error(f"{label(where)} gives " + " and ".join(
                    f"`{s.keys[0].name}:`" for s in kinds), *where,
                    hint=f"a source is one of {names}; split it into two sources")
            if not kinds:
                union = {k for s in self.kinds for k in s.allowed}
                for k in item:
                    if k not in union:
                        raise unknown_key(doc, k, where, None, self.kinds, sorted(union))
                raise doc.error(f"{label(where)} names no input", *where,
                                hint=f"give {names}")
            others = tuple(s for s in self.kinds if s is not kinds[0])
            out.append(kinds[0].check(doc, item, where, others))
        return out


def _close(word: Any, allowed) -> str | None:
    if not isinstance(word, str):
        return None
    near = difflib.get_close_matches(word, list(allowed), n=1, cutoff=0.6)
    if not near and SYNONYMS.get(word.lower()) in allowed:
        near = [SYNONYMS[word.lower()]]
    return f"did you mean '{near[0]}'?" if near else None


def unknown_key(doc: Located, key: Any, keys: tuple, section: Section | None,
                others: tuple = (), allowed=None):
    allowed = list(allowed if allowed is not None else section.allowed)
    hint = f"allowed: {', '.join(allowed)}"
    mean = _close(key, allowed)
    elsewhere = [s.name for s in others if key in s.allowed]
    if mean:
        hint += f"; {mean}"
    elif elsewhere:
        hint += f"; '{key}' belongs to a source of kind {elsewhere[0]}"
    return doc.error(f"unknown key '{key}' in {label(keys)}", *keys, key, hint=hint)
