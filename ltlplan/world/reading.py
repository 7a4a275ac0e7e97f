"""Reading JSON values with errors located by file and JSON path.

Every reader takes a :class:`Reader` (which knows the file) and the JSON path
of the value, so each message reads like
``maze.json: obstacles[3].polygon[2]: expected 2 numbers, got 3``.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from typing import Any, Iterable, NoReturn

import numpy as np

from ltlplan.errors import JsonInputError, LtlplanError, WorldError, warn


# Numerical limits of a world (docs/world-format.md, "Limits").  The planner's LPs and the
# verifier use absolute tolerances near 1e-9 m and relative ones near 1e-6-1e-9, and
# shapely/GEOS squares coordinates: beyond these ranges the numbers stop meaning what they say.

#: The largest |coordinate| of any point of a shape (metres).
MAX_COORDINATE = 1e9
#: The narrowest a workspace may be along any axis (metres).
MIN_WORKSPACE_WIDTH = 1e-2
#: The largest |coefficient| of a matrix (a custom robot's A and B, a shape's halfspaces A).
MAX_COEFFICIENT = 1e9
#: The largest |value| of a state (x0, state bounds) and of the input bound u_max.
MAX_STATE = 1e9
#: The range of the time step dt (seconds).
DT_RANGE = (1e-6, 1e4)


class _JsonObject(dict):
    """A JSON object that remembers keys given more than once (json keeps the last)."""

    duplicates: tuple[str, ...] = ()


def _object_pairs(pairs: list[tuple[str, Any]]) -> _JsonObject:
    obj = _JsonObject(pairs)
    if len(obj) != len(pairs):
        seen: set[str] = set()
        obj.duplicates = tuple(k for k, _ in pairs if k in seen or seen.add(k))
    return obj


#: The deepest nesting of arrays and objects accepted (world files nest 5 levels, plans 3).
MAX_NESTING = 64
#: The most digits an integer literal may have (a float holds about 309 before overflowing;
#: every limit of the world format is far below this).
MAX_INT_DIGITS = 40
#: The largest JSON document read (bytes): 256 MiB.
MAX_BYTES = 1 << 28


class HugeInt(float):
    """An integer literal with more than :data:`MAX_INT_DIGITS` digits, kept as ±inf with its length.

    The validators reject it with its JSON path (``regions.goal.box[0][1]:
    an integer of 400 digits is out of range``) instead of the decoder
    failing with an ``OverflowError`` or Python's 4300-digit limit.
    """

    digits: int

    def __new__(cls, text: str) -> "HugeInt":
        obj = super().__new__(cls, "-inf" if text.startswith("-") else "inf")
        obj.digits = len(text.lstrip("-"))
        return obj

    def __repr__(self) -> str:
        return f"an integer of {self.digits} digits"

    __str__ = __repr__


def _int(text: str) -> int | HugeInt:
    return HugeInt(text) if len(text) > MAX_INT_DIGITS + (text[0] == "-") else int(text)


def _line_col(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


_BRACKETS = re.compile(r'[\[\]{}"\\]')


def _check_nesting(text: str, source: str | None, error: type[JsonInputError]) -> None:
    """Fail at the first bracket nested deeper than :data:`MAX_NESTING` (json recurses per level)."""
    depth, in_string, escaped_at = 0, False, -2
    for m in _BRACKETS.finditer(text):
        ch, i = m.group(), m.start()
        if in_string:
            if ch == "\\" and escaped_at != i - 1:
                escaped_at = i
            elif ch == '"' and escaped_at != i - 1:
                in_string = False
            continue
        if ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > MAX_NESTING:
                line, col = _line_col(text, i)
                raise error(f"invalid JSON at line {line}, column {col}: nested more than {MAX_NESTING} levels deep",
                            source=source)
        elif ch in "]}":
            depth -= 1


def parse_json_text(text: str, *, source: str | None, error: type[JsonInputError] = WorldError) -> Any:
    """Parse JSON text; a syntax error becomes an ``error`` (default :class:`WorldError`) with line and column.

    ``NaN`` and ``Infinity`` are read as floats and integers longer than
    :data:`MAX_INT_DIGITS` digits as :class:`HugeInt` so that the validators
    can reject them with their JSON path; nesting deeper than
    :data:`MAX_NESTING` is refused before decoding.
    """
    text = text.removeprefix("\ufeff")
    _check_nesting(text, source, error)
    try:
        return json.loads(text, object_pairs_hook=_object_pairs, parse_constant=float, parse_int=_int)
    except json.JSONDecodeError as err:
        raise error(f"invalid JSON at line {err.lineno}, column {err.colno}: {err.msg}", source=source) from None
    except RecursionError:  # pragma: no cover - _check_nesting keeps the depth far below the limit
        raise error("invalid JSON: nested too deeply", source=source) from None


def decode_utf8(data: bytes, *, source: str | None, error: type[LtlplanError]) -> str:
    """``data`` as UTF-8 text without a byte-order mark; other bytes fail with their line and column."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        message = f"not UTF-8 text: byte 0x{data[err.start]:02x} at line {line}, column {column}"
        if issubclass(error, JsonInputError):
            raise error(message, source=source) from None
        raise error(f"not UTF-8 text (byte 0x{data[err.start]:02x})", source=source, line=line, column=column) from None
    return text.removeprefix("\ufeff")


def read_json_file(path: str | os.PathLike, *, error: type[JsonInputError] = WorldError) -> tuple[str, Any]:
    """``(source, value)`` of the JSON file at ``path``: decoding and syntax errors are located ``error``s.

    Unreadable files raise :class:`OSError` (the CLI names the file and the reason).
    """
    source = os.fspath(path)
    with open(source, "rb") as fh:
        data = fh.read(MAX_BYTES + 1)
    if len(data) > MAX_BYTES:
        raise error(f"larger than {MAX_BYTES >> 20} MiB: not read", source=source)
    text = decode_utf8(data, source=source, error=error)
    return source, parse_json_text(text, source=source, error=error)


def key_path(path: str, key: str) -> str:
    """The JSON path of member ``key`` of the object at ``path``."""
    return f"{path}.{key}" if path else key


def index_path(path: str, i: int) -> str:
    """The JSON path of element ``i`` of the array at ``path``."""
    return f"{path}[{i}]"


@dataclass(frozen=True)
class Reader:
    """Reads values of one JSON document, failing with located :class:`WorldError`s."""

    source: str | None

    def fail(self, path: str | None, message: str) -> NoReturn:
        raise WorldError(message, source=self.source, path=path or None)

    def warn(self, path: str | None, message: str) -> None:
        where = ": ".join(p for p in (self.source, path) if p)
        warn(f"{where}: {message}" if where else message)

    # -- containers ---------------------------------------------------------

    def obj(self, value: Any, path: str, *, required: Iterable[str] = (), optional: Iterable[str] = ()) -> dict:
        """An object with the ``required`` keys; keys neither required nor optional draw a warning."""
        if not isinstance(value, dict):
            self.fail(path, f"expected an object {{...}}, got {_kind(value)}")
        for dup in getattr(value, "duplicates", ()):
            self.fail(key_path(path, dup), "key given more than once")
        required = tuple(required)
        known = set(required) | set(optional)
        for key in required:
            if key not in value:
                self.fail(path, f"missing key '{key}'")
        for key in value:
            if key not in known:
                self.warn(path, f"unknown key '{key}' (ignored; known keys: {', '.join(sorted(known))})")
        return value

    def array(self, value: Any, path: str, *, min_len: int = 0, length: int | None = None) -> list:
        """A JSON array, optionally of an exact or minimal length."""
        if not isinstance(value, list):
            self.fail(path, f"expected an array [...], got {_kind(value)}")
        if length is not None and len(value) != length:
            self.fail(path, f"expected {length} entries, got {len(value)}")
        if len(value) < min_len:
            self.fail(path, f"expected at least {min_len} entries, got {len(value)}")
        return value

    # -- scalars ------------------------------------------------------------

    def number(self, value: Any, path: str, *, bound: float | None = None, unit: str = "") -> float:
        """A finite number (booleans are not numbers here), with ``|x| <= bound`` if a bound is given."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(path, f"expected a number, got {_kind(value)}")
        if isinstance(value, HugeInt):
            self.fail(path, f"out of range: {value!r}" + (f" (the limit is ±{bound:g}{unit})" if bound else ""))
        x = float(value)
        if not math.isfinite(x):
            self.fail(path, f"must be a finite number, got {value!r}")
        if bound is not None and abs(x) > bound:
            self.fail(path, f"out of range: {x:g} is beyond ±{bound:g}{unit} (the limits are in docs/world-format.md)")
        return x

    def positive(self, value: Any, path: str) -> float:
        x = self.number(value, path)
        if x <= 0:
            self.fail(path, f"must be > 0, got {x:g}")
        return x

    def integer(self, value: Any, path: str) -> int:
        if isinstance(value, HugeInt):
            self.fail(path, f"out of range: {value!r}")
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            self.fail(path, f"expected an integer, got {_kind(value)}")
        return value

    def string(self, value: Any, path: str) -> str:
        if not isinstance(value, str):
            self.fail(path, f"expected a string, got {_kind(value)}")
        return value

    # -- numeric arrays -----------------------------------------------------

    def vector(self, value: Any, path: str, *, length: int | None = None, min_len: int = 1,
               bound: float | None = None, unit: str = "") -> np.ndarray:
        """A 1-D array of finite numbers (each within ``±bound`` if given)."""
        items = self.array(value, path, length=length, min_len=min_len)
        return np.array([self.number(x, index_path(path, i), bound=bound, unit=unit) for i, x in enumerate(items)],
                        dtype=float)

    def matrix(self, value: Any, path: str, *, rows: int | None = None, cols: int | None = None,
               bound: float | None = None, unit: str = "") -> np.ndarray:
        """A 2-D array of finite numbers with consistent row lengths (each within ``±bound`` if given)."""
        items = self.array(value, path, length=rows, min_len=1)
        first = self.vector(items[0], index_path(path, 0), length=cols, bound=bound, unit=unit)
        out = [first]
        for i, row in enumerate(items[1:], start=1):
            out.append(self.vector(row, index_path(path, i), length=len(first), bound=bound, unit=unit))
        return np.array(out, dtype=float)


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, HugeInt):
        return repr(value)
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value!r}" if len(value) <= 40 else "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__
