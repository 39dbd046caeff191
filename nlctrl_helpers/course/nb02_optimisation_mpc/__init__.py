"""Notebook 02: its models, panels, exercise checks and errata."""
