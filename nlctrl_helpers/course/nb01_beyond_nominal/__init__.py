"""Notebook 01: its models, panels, exercise checks and errata."""
