"""Notebook 00: its models, panels, exercise checks and errata."""
