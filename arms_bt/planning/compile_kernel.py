"""Compile the checker's kernel ahead of time with numba's pycc: ``python -m arms_bt.planning.compile_kernel OUTDIR``.

Run by ``compiled.build`` on first use; by hand to see a failure's message.
"""

from __future__ import annotations

import sys


def main(out: str) -> None:
    from numba.pycc import CC

    from arms_bt.planning import kernel
    from arms_bt.planning.compiled import MODULE, SIGNATURES

    cc = CC(MODULE)
    cc.output_dir = out
    cc.verbose = False
    for name, signature in SIGNATURES.items():
        cc.export(name, signature)(getattr(kernel, name).py_func)
    cc.compile()


if __name__ == "__main__":
    main(sys.argv[1])
