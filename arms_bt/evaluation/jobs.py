"""The jobs of an evaluation and the key that says whether one is already done.

A job is one ``arms-bt run`` session: a task of a file, a seed, a noise and
its execution conditions (``perturbation``: the ``--perturb`` specs and
``monitor=off`` / ``recovery=off``, joined by " ; "; ``None`` for a plain run),
which are part of the row and of the key.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from arms_bt import __version__
from arms_bt.errors import InputError

DEFAULT_TIMEOUT = 300.0  # [s] wall-clock guard per job

MAX_JOBS = 10_000_000


@dataclass(frozen=True)
class Job:
    path: str  # absolute path of the task file, as workers open it
    file: str  # the path as the user wrote it (shown in rows and summaries)
    file_hash: str  # sha256 of the file's content
    task: str
    seed: int
    noise: float
    perturbation: str | None = None

    @property
    def key(self) -> str:
        """Content hash of the file, task, seed, noise, perturbation and arms-bt's version."""
        text = json.dumps([self.file_hash, self.task, self.seed, self.noise, self.perturbation, __version__])
        return hashlib.sha256(text.encode()).hexdigest()[:32]


SEPARATOR = " ; "


SCENE = "scene="  # the prefix of a job's scene override in its conditions (--scene)


def conditions(perturb: list[str], monitor: bool = True, recovery: bool = True, scene: Path | None = None) -> str | None:
    """The ``perturbation`` field of a job run under these conditions (None for a plain run)."""
    parts = [*perturb, *(["monitor=off"] if not monitor else []), *(["recovery=off"] if not recovery else []),
             *([SCENE + str(scene)] if scene is not None else [])]
    return SEPARATOR.join(parts) or None


def parse_conditions(text: str | None) -> tuple[list[str], bool, bool, Path | None]:
    """(perturbation specs, monitor, recovery, scene override) back from a job's ``perturbation`` field."""
    parts = text.split(SEPARATOR) if text else []
    scene = next((Path(p.removeprefix(SCENE)) for p in parts if p.startswith(SCENE)), None)
    return ([p for p in parts if p not in ("monitor=off", "recovery=off") and not p.startswith(SCENE)],
            "monitor=off" not in parts, "recovery=off" not in parts, scene)


def parse_seeds(text: str) -> list[int]:
    """``0-999``, ``3,7,3`` or a mix (``0-9,20``): the seeds in the given order, repeats dropped."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        try:
            a = int(lo)
            b = int(hi) if sep else a
        except ValueError:
            raise InputError(f"--seeds: not a seed or a range A-B: {part!r}") from None
        if a < 0 or b < a:
            raise InputError(f"--seeds: {part!r} must be N or A-B with 0 <= A <= B")
        if len(seeds) + b - a + 1 > MAX_JOBS:
            raise InputError(f"--seeds: more than {MAX_JOBS} seeds")
        seeds.extend(range(a, b + 1))
    return list(dict.fromkeys(seeds))


def parse_noises(text: str) -> list[float]:
    """``0,0.003,0.01``: estimator noise levels [m], in the given order, repeats dropped."""
    noises: list[float] = []
    for part in text.split(","):
        try:
            value = float(part)
        except ValueError:
            raise InputError(f"--noise: not a number: {part.strip()!r}") from None
        if not value >= 0 or value == float("inf"):
            raise InputError(f"--noise: must be 0 or more: {part.strip()!r}")
        noises.append(value)
    return list(dict.fromkeys(noises))


def file_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def make_jobs(files: list[Path], task: str | None, seeds: list[int], noises: list[float],
              perturbation: str | None = None) -> list[Job]:
    """Every (file, task, noise, seed): with no ``task``, each task of each file; InputError for a bad file (checked
    in the conditions' scene override, where they have one)."""
    from arms_bt.dsl.checker import check_file
    from arms_bt.dsl.load import load_task

    scene = parse_conditions(perturbation)[3]
    jobs: list[Job] = []
    for path in files:
        if not path.is_file():
            raise InputError(f"{path}: no such file")
        digest = file_hash(path)
        if task is not None:
            load_task(path, task, scene)  # InputError for a bad file or a missing task
            names = [task]
        else:
            result = check_file(path, scene)
            if not result.ok or result.program is None:
                raise InputError(f"{path}: {len(result.diagnostics)} error(s)", diagnostics=result.diagnostics)
            names = [t.name.text for t in result.program.tasks]
        for name in names:
            for noise in noises:
                jobs.extend(Job(str(path.resolve()), str(path), digest, name, seed, noise, perturbation) for seed in seeds)
    return list({j.key: j for j in jobs}.values())
