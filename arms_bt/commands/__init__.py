"""The command line: one module per subcommand, wired together by :mod:`arms_bt.commands.cli`.

``check`` (check.py), ``fmt`` (fmt.py), ``render`` (render.py), ``verify`` and ``run`` (task.py), ``explain``
(explain.py), ``eval`` (eval.py). Each builds its request from its own arguments; exit codes come from
:mod:`arms_bt.outcomes`. The process entry is :func:`arms_bt.entry.main` (the ``arms-bt`` console script, and
``python -m arms_bt``).
"""
