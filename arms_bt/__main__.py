"""``python -m arms_bt``: the same process entry as the ``arms-bt`` console script."""

from arms_bt.entry import main

main()
