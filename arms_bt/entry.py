"""The ``arms-bt`` console script: signal handlers first, then the command line.

Nothing but the standard library's ``signal``, ``os`` and ``threading`` is
imported before the handlers are in place (arms_bt/interrupts.py); a signal
that arrives before the command's report and recording are open is held and
honoured as soon as they are.
"""

from __future__ import annotations

import sys

from arms_bt import interrupts


def main() -> None:
    interrupts.install()
    from arms_bt.cli import main as cli_main

    sys.exit(cli_main())


if __name__ == "__main__":
    main()
