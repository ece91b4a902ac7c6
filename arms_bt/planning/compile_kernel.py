"""Compile the kernels ahead of time with numba's pycc: ``python -m arms_bt.planning.compile_kernel OUTDIR``.

Run by ``compiled.build`` on first use; by hand to see a failure's message.
"""

from __future__ import annotations

import sys


def main(out: str) -> None:
    import importlib

    from numba.pycc import CC

    from arms_bt.planning.compiled import MODULE, SIGNATURES

    cc = CC(MODULE)
    cc.output_dir = out
    cc.verbose = False
    for name, (module, signature) in SIGNATURES.items():
        cc.export(name, signature)(getattr(importlib.import_module(module), name).py_func)
    cc.compile()


if __name__ == "__main__":
    main(sys.argv[1])
