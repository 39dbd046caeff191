"""Notebook 04: its models, panels, exercise checks and errata."""
