"""Scenes: MJCF loading, name lookups and the scene declaration."""
