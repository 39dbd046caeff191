"""Notebook 03: its models, panels, exercise checks and errata."""
