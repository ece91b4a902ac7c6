"""arms-bt: a behaviour-tree executive for two-armed dexterous manipulation.

Importing the package changes nothing in the process: thread counts are set where processes start (the
console entry, eval's workers; arms_bt/settings.py), and every environment variable arms-bt reads is read there.
"""

__version__ = "0.1.0"
__all__ = ["__version__"]
