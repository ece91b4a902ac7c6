"""Manipulation sets and the behaviour library."""
