"""Jupyter side of the course: live-tuning panels and the figures they draw.

:mod:`.panels` (``Panel``), :mod:`.plots` and the canvas, blitting, coalescing and
artist-state helpers behind them.
"""
