"""Notebook 05: its models, panels, exercise checks and errata."""
