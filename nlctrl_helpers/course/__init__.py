"""One folder per course notebook: its models, panels, exercise checks and errata.

A course folder (``nb05_backstepping``, ...) imports only ``core``, ``widgets``,
``grading`` and the shared :mod:`nlctrl_helpers.errata`, never another course folder.
"""
