"""Mutations of a good input file, each a small plausible damage a real file suffers.

Every mutation is a function ``(data, rng) -> bytes``; the special inputs (a directory, a
FIFO, a device, a /proc file where a file belongs) are named in ``SPECIAL`` and made by the
runner.  The ``rng`` is a ``random.Random`` so that a (seed, mutation) pair is reproducible.
"""
from __future__ import annotations

import random
import re

NUMBER = re.compile(rb"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.])")
INTEGER = re.compile(rb"(?<![\w.\-+])\d+(?![\w.])")
BAD_NUMBERS = [b"nan", b"NaN", b"inf", b"-inf", b"Infinity", b"1e308", b"-1e308", b"1e400",
               b"-0", b"0", b"1e20", b"-1e20", b"9223372036854775808", b"1e-320", b"abc",
               b"", b"1,5", b"0x10", b"--1", b"1e", b".", b"1.2.3", b"\"\"", b"null",
               b"99999999999999999999999999", b"-1"]
YAML_VALUES = [b"[1, 2]", b"{a: 1}", b"null", b"~", b"\"text\"", b"true", b".nan", b".inf",
               b"-.inf", b"1e400", b"[]", b"{}", b"[[1]]", b"!!binary aGk=", b"2026-01-01",
               b"*missing", b"&a 1", b"'", b"|", b"- x"]


def truncate(data: bytes, rng: random.Random) -> bytes:
    return data[:rng.randrange(len(data) + 1)] if data else data


def truncate_mid_number(data: bytes, rng: random.Random) -> bytes:
    hits = [m for m in NUMBER.finditer(data) if m.end() - m.start() > 1]
    if not hits:
        return truncate(data, rng)
    m = rng.choice(hits)
    return data[:rng.randrange(m.start() + 1, m.end())]


def flip_bytes(data: bytes, rng: random.Random) -> bytes:
    if not data:
        return b"\xff"
    out = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        i = rng.randrange(len(out))
        out[i] = rng.randrange(256) if rng.random() < 0.5 else out[i] ^ (1 << rng.randrange(8))
    return bytes(out)


def _lines(data: bytes) -> list[bytes]:
    return data.splitlines(keepends=True) or [b""]


def delete_line(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    del lines[rng.randrange(len(lines))]
    return b"".join(lines)


def duplicate_line(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    lines.insert(i, lines[i])
    return b"".join(lines)


def swap_lines(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[i], lines[j] = lines[j], lines[i]
    return b"".join(lines)


def keep_header(data: bytes, rng: random.Random) -> bytes:
    return b"".join(_lines(data)[:rng.randint(1, 3)])


def bad_number(data: bytes, rng: random.Random) -> bytes:
    hits = list(NUMBER.finditer(data))
    if not hits:
        return flip_bytes(data, rng)
    out = data
    for m in sorted(rng.sample(hits, min(len(hits), rng.randint(1, 3))),
                    key=lambda m: -m.start()):
        out = out[:m.start()] + rng.choice(BAD_NUMBERS) + out[m.end():]
    return out


def huge_integer(data: bytes, rng: random.Random) -> bytes:
    """An integer field (an index, a count, a frame) replaced by a float too large for int64."""
    hits = list(INTEGER.finditer(data))
    if not hits:
        return bad_number(data, rng)
    m = rng.choice(hits)
    return data[:m.start()] + rng.choice([b"1e20", b"-1e20", b"1e308", b"inf", b"nan",
                                         b"9223372036854775808", b"-0", b"2.5"]) + data[m.end():]


def non_numeric(data: bytes, rng: random.Random) -> bytes:
    hits = list(NUMBER.finditer(data))
    if not hits:
        return flip_bytes(data, rng)
    m = rng.choice(hits)
    return data[:m.start()] + rng.choice([b"x", b"N/A", b"--", b"#", b"1.0.0", b"\t"]) \
        + data[m.end():]


def bom(data: bytes, rng: random.Random) -> bytes:
    return b"\xef\xbb\xbf" + data


def utf16(data: bytes, rng: random.Random) -> bytes:
    text = data.decode("utf-8", errors="replace")
    return text.encode(rng.choice(["utf-16", "utf-16-le", "utf-16-be"]))


def crlf(data: bytes, rng: random.Random) -> bytes:
    return data.replace(b"\r\n", b"\n").replace(b"\n", rng.choice([b"\r\n", b"\r"]))


def latin1(data: bytes, rng: random.Random) -> bytes:
    i = rng.randrange(len(data) + 1)
    return data[:i] + rng.choice([b"\xe9", b"\xb0", b"\xb5", b"\xe4\xf6", b"\x80\x81"]) + data[i:]


def long_line(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i = rng.randrange(len(lines) + 1)
    filler = rng.choice([b"1,", b"x", b"9", b" ", b"\"", b"["])
    lines.insert(i, filler * rng.choice([10_000, 100_000, 400_000]) + b"\n")
    return b"".join(lines)


def empty(data: bytes, rng: random.Random) -> bytes:
    return rng.choice([b"", b"\n", b"   \n\n", b"\x00" * 16, b"#\n"])


def binary_garbage(data: bytes, rng: random.Random) -> bytes:
    return bytes(rng.randrange(256) for _ in range(rng.choice([16, 512, 4096])))


def nul_bytes(data: bytes, rng: random.Random) -> bytes:
    i = rng.randrange(len(data) + 1)
    return data[:i] + b"\x00" * rng.randint(1, 4) + data[i:]


def control_chars(data: bytes, rng: random.Random) -> bytes:
    i = rng.randrange(len(data) + 1)
    return data[:i] + rng.choice([b"\x1b[31m", b"\x07", b"\x0c", b"\x1b]0;x\x07"]) + data[i:]


# --- YAML inputs

def alias_bomb(data: bytes, rng: random.Random) -> bytes:
    levels = rng.randint(8, 12)
    out = [b'a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for k in range(1, levels):
        refs = b",".join(b"*a%d" % (k - 1) for _ in range(9))
        out.append(b"a%d: &a%d [%s]" % (k, k, refs))
    bomb = b"\n".join(out) + b"\n"
    if rng.random() < 0.5:
        return bomb + b"bomb: *a%d\n" % (levels - 1)
    return data + b"\n" + bomb          # after the document's own keys


def deep_nesting(data: bytes, rng: random.Random) -> bytes:
    depth = rng.choice([200, 2000, 20000, 100000])
    kind = rng.random()
    if kind < 0.4:
        return b"x: " + b"[" * depth + b"]" * depth + b"\n"
    if kind < 0.7:
        return data + b"\ndeep: " + b"{a: " * depth + b"1" + b"}" * depth + b"\n"
    return b"".join(b"  " * i + b"k:\n" for i in range(min(depth, 3000))) + b"  " * 3000 + b"v\n"


def yaml_value(data: bytes, rng: random.Random) -> bytes:
    """A value after a ``key:`` (or a list item) replaced by one of another type."""
    hits = list(re.finditer(rb"(?m)(?:^\s*-\s+|:\s+|\[\s*|,\s*)([^\s,\[\]{}#][^,\[\]{}#\n]*)",
                            data))
    if not hits:
        return bad_number(data, rng)
    m = rng.choice(hits)
    return data[:m.start(1)] + rng.choice(YAML_VALUES + BAD_NUMBERS) + data[m.end(1):]


def yaml_anchor(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    return b"".join(lines[:i]) + rng.choice([b"x: &x {a: *x}\n", b"<<: *nope\n", b"? [a]\n: 1\n",
                                             b"y: &y [*y]\n", b"--- \n---\n", b"%YAML 9.9\n",
                                             b"!!python/object:os.system {}\n"]) \
        + b"".join(lines[i:])


TEXT = [truncate, truncate_mid_number, flip_bytes, delete_line, duplicate_line, swap_lines,
        keep_header, bad_number, huge_integer, non_numeric, bom, utf16, crlf, latin1,
        long_line, empty, binary_garbage, nul_bytes, control_chars]
YAML = [alias_bomb, deep_nesting, yaml_value, yaml_anchor]
BINARY = [truncate, flip_bytes, empty, binary_garbage, nul_bytes, huge_integer]
SPECIAL = ["directory", "fifo", "/dev/zero", "/dev/null", "/proc/self/environ"]


def choices(yaml: bool, binary: bool) -> list[str]:
    """The mutation names that fit an input, YAML ones weighted up for YAML inputs."""
    if binary:
        names = [f.__name__ for f in BINARY]
    else:
        names = [f.__name__ for f in TEXT]
        if yaml:
            names += [f.__name__ for f in YAML] * 3
    return names + SPECIAL


def unchanged(data: bytes, rng: random.Random) -> bytes:
    """The good input itself (``--baseline``: every case must succeed on it)."""
    return data


BY_NAME = {f.__name__: f for f in TEXT + YAML + BINARY + [unchanged]}


def mutate(name: str, data: bytes, rng: random.Random) -> bytes:
    return BY_NAME[name](data, rng)
