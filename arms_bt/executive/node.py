"""Node identity in a compiled tree: a readable, unique path per node."""

from __future__ import annotations

import py_trees


class Identified:
    """Mixed into every node class arms-bt compiles; ``compile_task`` sets ``node_id``."""

    node_id: str = ""


def node_path(node: py_trees.behaviour.Behaviour) -> str:
    """The node's id: its ``node_id`` for compiled nodes, the parent's id and its name for atomic leaves."""
    own = getattr(node, "node_id", "")
    if own:
        return str(own)
    return f"{node_path(node.parent)}/{node.name}" if node.parent is not None else node.name
