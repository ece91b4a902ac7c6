"""Where the data that arms-bt needs at run time lives.

A wheel carries ``models/`` inside the package (``arms_bt/models``, put there
by the build's force-include); a checkout or an editable install finds the
top-level ``models/`` folder beside the package.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def models_dir() -> Path:
    """The folder holding robot/, scenes/ and manipulation/ data."""
    shipped = _PACKAGE / "models"
    if shipped.is_dir():
        return shipped
    return _PACKAGE.parent / "models"


def scenes_dir() -> Path:
    return models_dir() / "scenes"


def manipulation_dir() -> Path:
    return models_dir() / "manipulation"
