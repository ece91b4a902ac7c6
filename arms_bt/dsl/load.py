"""A task file loaded: checked (no physics), its task chosen and expanded; what every command starts from."""

from __future__ import annotations

from pathlib import Path

from arms_bt.dsl.ast import Program, Task
from arms_bt.dsl.checker import check_file
from arms_bt.dsl.expand import expand_task
from arms_bt.errors import InputError

__all__ = ["load_task"]


def load_task(path: Path, task: str | None, scene: Path | None = None) -> tuple[Program, Task, Path]:
    """Checked program, the chosen expanded task and the scene's path; InputError otherwise.

    ``scene``: a scene file to check and run the task in instead of the one its file's ``scene`` line names."""
    result = check_file(path, scene)
    if not result.ok:
        raise InputError(f"{path}: {len(result.diagnostics)} error(s)", diagnostics=result.diagnostics)
    program, declaration = result.program, result.scene
    assert program is not None and declaration is not None  # a clean check has both
    names = [t.name.text for t in program.tasks]
    if task is None:
        if len(names) != 1:
            raise InputError(f"{path} holds {len(names)} tasks; choose one with --task: {', '.join(names)}")
        task = names[0]
    elif task not in names:
        raise InputError(f"{path} has no task {task!r}; its tasks: {', '.join(names)}")
    return program, expand_task(program, task), declaration.path
