"""The ``.task`` language: grammar, parser, checker, expansion and formatter.

Typical use::

    from arms_bt.dsl import check_file, expand_task, format_diagnostic

    result = check_file(path)
    for d in result.diagnostics:
        print(format_diagnostic(d, result.source))
    if result.ok:
        task = expand_task(result.program, "pick")

The reference of the language is ``dsl/README.md``.

The package's names are imported from their modules on first use (PEP 562),
so that ``arms-bt check`` loads the checker's modules only, not the formatter.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from arms_bt.dsl.ast import (
        KEYWORDS,
        Beh,
        Call,
        Choose,
        Define,
        Estimate,
        Expanded,
        Linked,
        Name,
        Option,
        Program,
        Route,
        Seq,
        Span,
        Stmt,
        Task,
        walk,
    )
    from arms_bt.dsl.braces import MAX_DEPTH
    from arms_bt.dsl.checker import CheckResult, check_bytes, check_file, check_program, check_source
    from arms_bt.dsl.diagnostics import CODES, Diagnostic, format_diagnostic, to_json
    from arms_bt.dsl.expand import effective_options, expand_task
    from arms_bt.dsl.fmt import FormatResult, format_bytes, format_program
    from arms_bt.dsl.parser import ParseResult, parse, parse_source

_MODULE_OF = {
    "KEYWORDS": "arms_bt.dsl.ast",
    "Beh": "arms_bt.dsl.ast",
    "Call": "arms_bt.dsl.ast",
    "Choose": "arms_bt.dsl.ast",
    "Define": "arms_bt.dsl.ast",
    "Estimate": "arms_bt.dsl.ast",
    "Expanded": "arms_bt.dsl.ast",
    "Linked": "arms_bt.dsl.ast",
    "Name": "arms_bt.dsl.ast",
    "Option": "arms_bt.dsl.ast",
    "Program": "arms_bt.dsl.ast",
    "Route": "arms_bt.dsl.ast",
    "Seq": "arms_bt.dsl.ast",
    "Span": "arms_bt.dsl.ast",
    "Stmt": "arms_bt.dsl.ast",
    "Task": "arms_bt.dsl.ast",
    "walk": "arms_bt.dsl.ast",
    "MAX_DEPTH": "arms_bt.dsl.braces",
    "CheckResult": "arms_bt.dsl.checker",
    "check_bytes": "arms_bt.dsl.checker",
    "check_file": "arms_bt.dsl.checker",
    "check_program": "arms_bt.dsl.checker",
    "check_source": "arms_bt.dsl.checker",
    "CODES": "arms_bt.dsl.diagnostics",
    "Diagnostic": "arms_bt.dsl.diagnostics",
    "format_diagnostic": "arms_bt.dsl.diagnostics",
    "to_json": "arms_bt.dsl.diagnostics",
    "effective_options": "arms_bt.dsl.expand",
    "expand_task": "arms_bt.dsl.expand",
    "FormatResult": "arms_bt.dsl.fmt",
    "format_bytes": "arms_bt.dsl.fmt",
    "format_program": "arms_bt.dsl.fmt",
    "ParseResult": "arms_bt.dsl.parser",
    "parse": "arms_bt.dsl.parser",
    "parse_source": "arms_bt.dsl.parser",
}


def __getattr__(name: str) -> Any:
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'arms_bt.dsl' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


__all__ = [
    "CODES",
    "KEYWORDS",
    "MAX_DEPTH",
    "Beh",
    "Call",
    "CheckResult",
    "Choose",
    "Define",
    "Diagnostic",
    "Estimate",
    "Expanded",
    "FormatResult",
    "Linked",
    "Name",
    "Option",
    "ParseResult",
    "Program",
    "Route",
    "Seq",
    "Span",
    "Stmt",
    "Task",
    "check_bytes",
    "check_file",
    "check_program",
    "check_source",
    "effective_options",
    "expand_task",
    "format_bytes",
    "format_diagnostic",
    "format_program",
    "parse",
    "parse_source",
    "to_json",
    "walk",
]
