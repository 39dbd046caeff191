"""Notebook 07: its models, panels, exercise checks and errata."""
