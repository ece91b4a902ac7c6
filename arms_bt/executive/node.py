"""Node identity in a compiled tree: a readable, unique path per node."""

from __future__ import annotations

from collections.abc import Callable

import py_trees
from py_trees.common import Status


class Identified:
    """Mixed into every node class arms-bt compiles; ``compile_task`` sets ``node_id``.

    ``on_event``, when set (by the executor), hears ``(node id, "before")`` as the node starts and
    ``(node id, "after")`` as it ends with SUCCESS or FAILURE.
    """

    node_id: str = ""
    on_event: Callable[[str, str], None] | None = None

    def initialise(self) -> None:
        if self.on_event is not None:
            self.on_event(node_path(self), "before")  # type: ignore[arg-type]
        super().initialise()  # type: ignore[misc]

    def terminate(self, new_status: Status) -> None:
        if self.on_event is not None and new_status in (Status.SUCCESS, Status.FAILURE):
            self.on_event(node_path(self), "after")  # type: ignore[arg-type]
        super().terminate(new_status)  # type: ignore[misc]


def node_path(node: py_trees.behaviour.Behaviour) -> str:
    """The node's id: its ``node_id`` for compiled nodes, the parent's id and its name for atomic leaves."""
    own = getattr(node, "node_id", "")
    if own:
        return str(own)
    return f"{node_path(node.parent)}/{node.name}" if node.parent is not None else node.name
