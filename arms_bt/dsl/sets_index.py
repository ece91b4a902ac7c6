"""Which manipulation sets exist, for the checker: the keys of ``models/manipulation/OBJECT/BEHAVIOUR.json``.

The checker (E060) needs to know whether a set exists for a behaviour on an
object and, for a file of a behaviour with a secondary object, which
secondaries it holds; it never needs the candidates. This module reads only
that, with the standard library (no numpy, no physics), and keeps what it read
per process, keyed by the file's path and modification time (so a file that
is regenerated is read again); :func:`arms_bt.caches.clear` drops it.

The shapes are those of :func:`arms_bt.manipulation.sets.load_set`: a
``"candidates"`` list (one set, whatever the secondary), ``"surfaces"`` (or
``"secondaries"``) mapping each secondary to its list, or ``"candidates"``
with ``"secondary": NAME`` (a set for that one secondary).
"""

from __future__ import annotations

import json
import os
from functools import lru_cache
from pathlib import Path

from arms_bt import caches
from arms_bt.resources import manipulation_dir

__all__ = ["SetEntry", "read_entry", "set_entry", "set_path", "sets_root"]


class SetEntry:
    """What one set file holds: ``secondaries`` is ``None`` for a set that does not depend on a secondary.

    A plain class, not a dataclass: ``arms-bt check`` imports this module, and a dataclass costs a millisecond."""

    __slots__ = ("counts", "path", "secondaries")

    def __init__(self, path: Path, secondaries: frozenset[str] | None, counts: dict[str | None, int] | None = None) -> None:
        self.path, self.secondaries = path, secondaries
        self.counts = counts or {}  # candidates per secondary (key None: one set, whatever the secondary)

    def __repr__(self) -> str:
        return f"SetEntry({self.path!r}, {self.secondaries!r}, {self.counts!r})"

    def has(self, secondary: str) -> bool:
        return self.secondaries is None or secondary in self.secondaries


def sets_root() -> Path:
    """The folder the sets are looked up in (the one :func:`~arms_bt.manipulation.sets.load_set` reads)."""
    return manipulation_dir()


def set_path(obj: str, behaviour: str, root: Path | None = None) -> Path:
    return (root or sets_root()) / obj / f"{behaviour}.json"


def set_entry(obj: str, behaviour: str, root: Path | None = None) -> SetEntry | None:
    """The set file of ``behaviour`` on ``obj``, or ``None`` when there is none."""
    return read_entry(set_path(obj, behaviour, root))


def read_entry(path: Path) -> SetEntry | None:
    """What the set file at ``path`` holds, or ``None`` when there is no such file."""
    try:
        stat = os.stat(path)
    except OSError:
        return None
    if not os.path.isfile(path):
        return None
    return _read(str(path), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=256)
def _read(path: str, mtime_ns: int, size: int) -> SetEntry:
    del mtime_ns, size  # part of the key only: a rewritten file is read again
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        # unreadable or not JSON: it exists; loading it says what is wrong when it is used
        return SetEntry(Path(path), None)
    if not isinstance(data, dict):
        return SetEntry(Path(path), None)
    keyed = data.get("surfaces") or data.get("secondaries")
    if isinstance(keyed, dict):
        counts: dict[str | None, int] = {str(k): len(v) for k, v in keyed.items() if isinstance(v, list)}
        return SetEntry(Path(path), frozenset(str(k) for k in keyed), counts)
    candidates = data.get("candidates")
    secondary = data.get("secondary")
    counts = {secondary if isinstance(secondary, str) else None: len(candidates)} if isinstance(candidates, list) else {}
    if isinstance(secondary, str):
        return SetEntry(Path(path), frozenset({secondary}), counts)
    return SetEntry(Path(path), None, counts)


caches.register(_read.cache_clear)
