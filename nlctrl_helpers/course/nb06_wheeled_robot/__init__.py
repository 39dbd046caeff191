"""Notebook 06: its models, panels, exercise checks and errata."""
