"""Modules loaded on first use, so that light modules may name heavy ones.

Behaviour modules hold their language spec (which ``arms-bt check`` reads in
a few milliseconds) and their motion code (which needs NumPy, MuJoCo and
toppra) in one file. They name the heavy modules through :func:`lazy_module`:
the import happens when an attribute is first read, never at ``check`` time.
The standard library's :class:`importlib.util.LazyLoader` does the work.
"""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType

__all__ = ["lazy_module"]


def lazy_module(name: str) -> ModuleType:
    """The module ``name``, imported for real when one of its attributes is first read."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)
    if spec is None or spec.loader is None:
        raise ImportError(f"no module named {name!r}")
    loader = importlib.util.LazyLoader(spec.loader)
    spec.loader = loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    loader.exec_module(module)
    return module
