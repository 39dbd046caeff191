"""Jupyter side of the course: live-tuning panels and the figures they draw.

:mod:`.panels` (``Panel``), :mod:`.builder` (``panel_from``, with which the course panels
are built), :mod:`.plots` and the canvas, blitting, coalescing and artist-state helpers
behind them.
"""
