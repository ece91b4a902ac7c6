"""The ``.task`` language: grammar, parser, checker, expansion and formatter.

Typical use::

    from arms_bt.dsl import check_file, expand_task, format_diagnostic

    result = check_file(path)
    for d in result.diagnostics:
        print(format_diagnostic(d, result.source))
    if result.ok:
        task = expand_task(result.program, "pick")

The reference of the language is ``dsl/README.md``.
"""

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
