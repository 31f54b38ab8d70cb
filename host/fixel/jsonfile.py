"""Strict reading of the JSON input files (scene files, animation rigs).

json.loads keeps the last value of a key given twice in one object without a word (a second
"translate" of a bone replaced the first, a second mesh of one name the first mesh), and a
file nested a few thousand lists deep raises a bare RecursionError. `loads` records the
repeated keys of each object (`repeated`, `refuse_repeated_keys`) and turns the recursion
into an InputError (or the caller's kind of it) naming the file.
"""
from __future__ import annotations

import json
from typing import Any, Dict, List, Optional, Tuple, Type

from fixel.errors import InputError


class JSONObject(Dict[str, Any]):
    """A JSON object as read from a file, with the keys it gave more than once."""

    twice: Tuple[str, ...] = ()


def object_pairs(pairs: List[Tuple[str, Any]]) -> JSONObject:
    """The object_pairs_hook of json.loads that records repeated keys."""
    d = JSONObject(pairs)
    if len(d) != len(pairs):
        keys = [k for k, _ in pairs]
        d.twice = tuple(dict.fromkeys(k for i, k in enumerate(keys) if k in keys[:i]))
    return d


def loads(text: str, where: str, error: Type[InputError] = InputError) -> Any:
    """json.loads with repeated keys recorded. A file nested too deeply is an `error` naming
    `where`; the JSON's own errors (json.JSONDecodeError, a ValueError) are left to the caller."""
    try:
        return json.loads(text, object_pairs_hook=object_pairs)
    except RecursionError:
        raise error(f"{where}: invalid JSON: nested too deeply") from None


def repeated(value: Any) -> Optional[str]:
    """The first key an object read by `loads` gave twice, or None."""
    twice: Tuple[str, ...] = getattr(value, "twice", ())
    return twice[0] if twice else None


def twice_message(key: str) -> str:
    return f"key {key!r} is given twice; JSON keeps only the last one"


def refuse_repeated_keys(data: Any, where: str, error: Type[InputError] = InputError) -> None:
    """An `error` naming the JSON path of the first object (depth first, in file order) that
    gives a key twice. A loop, not recursion, for deeply nested files."""
    stack: List[Tuple[str, Any]] = [("", data)]
    while stack:
        at, v = stack.pop()
        key = repeated(v)
        if key is not None:
            raise error(f"{where}: {at or '(top level)'}: {twice_message(key)}")
        if isinstance(v, dict):
            children = [(f"{at}.{k}" if at else k, x) for k, x in v.items()]
        elif isinstance(v, list):
            children = [(f"{at}[{i}]", x) for i, x in enumerate(v)]
        else:
            continue
        stack.extend(reversed([(w, x) for w, x in children if isinstance(x, (dict, list))]))
