"""The behaviour library: one module per behaviour, found by looking in this package.

``REGISTRY`` maps each name to its language spec (what ``arms-bt check``
reads; importing this package loads no physics). :func:`implementation`
gives the executable :class:`~arms_bt.manipulation.behaviour.Behaviour` of a
name, or raises :class:`~arms_bt.errors.Unsupported` for a behaviour the
language knows but arms-bt cannot carry out yet. Adding a behaviour is
adding a module here (and its manipulation-set data): a module defines
``SPEC``, when it can be executed ``BEHAVIOUR`` (its class), and where it makes
its own sets offline ``generate(source, obj)`` (:func:`generators`).

Shared per process: one ``Behaviour`` instance per name (:func:`implementation`),
so instances hold no state of a run.
"""

from __future__ import annotations

import pkgutil
from collections.abc import Callable, Mapping
from importlib import import_module
from types import MappingProxyType, ModuleType
from typing import Any

from arms_bt.errors import Unsupported
from arms_bt.manipulation.behaviour import Behaviour
from arms_bt.manipulation.spec import NODE_OPTIONS, ROLES, BehaviourSpec, OptionSpec

__all__ = ["NODE_OPTIONS", "REGISTRY", "ROLES", "BehaviourSpec", "OptionSpec", "executable", "generators", "get", "implementation"]

_MODULES: Mapping[str, ModuleType] = MappingProxyType({
    info.name: import_module(f"{__name__}.{info.name}") for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name)
})

REGISTRY: Mapping[str, BehaviourSpec] = MappingProxyType({m.SPEC.name: m.SPEC for m in _MODULES.values()})
"""Every behaviour of the library, by name."""

_INSTANCES: dict[str, Behaviour] = {}


def get(name: str) -> BehaviourSpec:
    """The spec of the behaviour called ``name``; raises ``KeyError`` listing the known ones."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown behaviour {name!r}; known: {', '.join(sorted(REGISTRY))}") from None


def executable() -> tuple[str, ...]:
    """The names of the behaviours that arms-bt can verify and execute."""
    return tuple(n for n, m in _module_by_name().items() if getattr(m, "BEHAVIOUR", None) is not None)


def implementation(name: str) -> Behaviour:
    """The executable behaviour ``name`` (one shared instance); Unsupported if it has no motion yet."""
    if name not in _INSTANCES:
        cls = getattr(_module_by_name()[get(name).name], "BEHAVIOUR", None)
        if cls is None:
            raise Unsupported(f"behaviour {name!r} is in the language but has no motion yet "
                              f"(executable: {', '.join(executable())})")
        _INSTANCES[name] = cls()
    return _INSTANCES[name]


def generators() -> dict[str, Callable[[Any, str], dict[str, Any] | None]]:
    """Each behaviour's ``generate(source, obj)``, by name, for the modules that make their own sets offline
    (tools/gen_manipulation_sets.py calls them; arms_bt/manipulation/set_geometry.py says what ``source`` is)."""
    return {n: m.generate for n, m in _module_by_name().items() if callable(getattr(m, "generate", None))}


def _module_by_name() -> dict[str, ModuleType]:
    return {m.SPEC.name: m for m in _MODULES.values()}
