"""Fixtures shared by the unit tests."""

import pytest


@pytest.fixture
def quick_wall_clock(monkeypatch):
    """Make ``call_bounded`` stop a child that stopped computing at its bound, not 8 s later.

    A sleeping or blocked child uses no CPU time, so its CPU-time bound never fires and only
    the wall clock ends it, after ``timeout * _WALL_FACTOR + _WALL_MARGIN`` (8 s for a 0.3 s
    bound). Tests that take that path only to see what a timeout looks like (the message,
    from a thread) wait for the bound itself instead; the defaults are untouched elsewhere.
    """
    from nlctrl_helpers.core import symbolic

    monkeypatch.setattr(symbolic, "_WALL_FACTOR", 1.0)
    monkeypatch.setattr(symbolic, "_WALL_MARGIN", 0.0)
