"""arms-bt: a behaviour-tree executive for two-armed dexterous manipulation."""

__version__ = "0.1.0"
__all__ = ["__version__"]
