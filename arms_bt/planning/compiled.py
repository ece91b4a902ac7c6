"""The compiled kernels (the checker's, the servo loop's), compiled once ahead of time and loaded without numba.

``planning/kernel.py`` and ``execution/servo_kernel.py`` are numba code. Loading numba and its JIT machinery costs about
0.5 s per process even when the compiled code is cached on disk, more than
the whole of a typical verification; so on first use the kernel is compiled
ahead of time with numba's ``pycc`` into an extension module in a cache
folder (``$ARMS_BT_CACHE``, else ``$XDG_CACHE_HOME/arms_bt``, else
``~/.cache/arms_bt``), named by a hash of the kernel's source, numba's and
Python's versions. Later processes import that module in a millisecond.
Where it cannot be built (no C compiler, a read-only home, a numba without
pycc), the JIT kernel is used with numba's own on-disk cache (cache=True).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import importlib.util
import os
import subprocess  # noqa: F401 - SubprocessError is caught in kernel()
import sys
import sysconfig
from functools import cache
from pathlib import Path
from types import ModuleType, SimpleNamespace

from arms_bt import settings

CLEAR, HIT, UNDECIDED = 0, 1, 2  # a state's verdict from the fast test
MODULE = "arms_bt_kernel"
_F2, _I2, _F1, _I1 = "f8[:, ::1]", "i8[:, ::1]", "f8[::1]", "i8[::1]"
_MODEL = f"{_F2}, {_I2}, {_F2}, {_I2}, {_F2}, {_F2}, {_I1}, {_I2}, f8, {_F2}, {_I1}"
# every exported function: (the module that holds its numba source, its signature)
SIGNATURES = {
    "check_states": ("arms_bt.planning.kernel", f"UniTuple(i8, 2)({_F2}, i8, {_MODEL})"),
    "check_edge": ("arms_bt.planning.kernel", f"UniTuple(i8, 2)({_F1}, {_F1}, {_F1}, i8, {_MODEL}, {_F1})"),
    "servo": ("arms_bt.physics.servo_kernel",
              f"UniTuple(i8, 2)({_I1}, {_F1}, {_I1}, {_F2}, i8, i8, i8, {_F1}, {_I1}, f8, {_I2}, {_F2}, {_I2}, {_F2}, "
              f"{_F1}, {_F2}, i4[::1], i4[::1], i8, i4[:], {_F1}, f8, {_F2}, {_F2})"),
}
_SOURCES = sorted({module for module, _ in SIGNATURES.values()})
_ROOT = Path(__file__).resolve().parents[2]


def _numba_version() -> bytes:
    """numba's version file, found without importing numba (importlib.metadata costs 30 ms)."""
    spec = importlib.util.find_spec("numba")
    if spec is None or spec.origin is None:
        return b"none"
    version = Path(spec.origin).with_name("_version.py")
    return version.read_bytes() if version.exists() else spec.origin.encode()


def _tag() -> str:
    h = hashlib.sha256()
    for module in _SOURCES:
        h.update(_ROOT.joinpath(*module.split(".")).with_suffix(".py").read_bytes())
    h.update(repr(sorted(SIGNATURES.items())).encode())
    h.update(_numba_version())
    h.update(f"{sys.version} {sysconfig.get_platform()}".encode())
    return h.hexdigest()[:16]


def _path(folder: Path) -> Path:
    return folder / (MODULE + (sysconfig.get_config_var("EXT_SUFFIX") or ".so"))


def _load_extension(path: Path) -> ModuleType:
    loader = importlib.machinery.ExtensionFileLoader(MODULE, str(path))
    spec = importlib.util.spec_from_file_location(MODULE, str(path), loader=loader)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def build(folder: Path) -> Path:
    """Compile the kernel ahead of time into folder (in a child process: pycc warns and wants setuptools)."""
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".build-{os.getpid()}"
    tmp.mkdir(exist_ok=True)
    subprocess.run([sys.executable, "-W", "ignore", "-m", "arms_bt.planning.compile_kernel", str(tmp)],
                   check=True, capture_output=True, timeout=600)
    built = _path(tmp)
    target = _path(folder)
    seal = tmp / "seal"
    seal.write_text(_digest(built))
    os.replace(built, target)  # atomic: a concurrent builder's result is as good as ours
    os.replace(seal, _seal(target))  # the build's size and hash, checked before every load
    for leftover in tmp.iterdir():
        leftover.unlink()
    tmp.rmdir()
    return target


def _seal(path: Path) -> Path:
    return path.with_name(path.name + ".sha256")


def _digest(path: Path) -> str:
    data = path.read_bytes()
    return f"{len(data)} {hashlib.sha256(data).hexdigest()}"


def _intact(path: Path) -> bool:
    """Whether the built kernel is the file its build sealed (a truncated or damaged one would crash the process when
    loaded: SIGBUS, no message). About a millisecond."""
    seal = _seal(path)
    return path.exists() and seal.exists() and seal.read_text() == _digest(path)


@cache
def kernel() -> ModuleType | SimpleNamespace:
    """The compiled functions of SIGNATURES (the checker's and the servo's): the ahead-of-time build, else numba's JIT."""
    if not settings.jit_kernels():
        folder = settings.cache_dir() / _tag()
        try:
            path = _path(folder)
            if not _intact(path):
                if path.exists() and _seal(path).exists():  # sealed and changed since (unsealed: an older arms-bt's)
                    print(f"arms-bt: the compiled kernels in {folder} are damaged (not the file their build sealed); "
                          "building them again", file=sys.stderr)
                build(folder)
            return _load_extension(path)
        except (OSError, subprocess.SubprocessError, ImportError) as exc:
            # said once per process (kernel() is cached): the JIT costs about 10 s of start-up, and a user should know why
            print(f"arms-bt: the ahead-of-time kernels in {folder} could not be built or loaded ({type(exc).__name__}: "
                  f"{str(exc).splitlines()[0] if str(exc) else ''}); compiling them just in time instead (slower start)",
                  file=sys.stderr)
    return SimpleNamespace(**{name: getattr(importlib.import_module(module), name) for name, (module, _) in SIGNATURES.items()})
