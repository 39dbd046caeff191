"""Coalescing of rapid requests: only the newest values are ever computed.

A slider dragged in JupyterLab sends many value changes. Computing each one in
turn makes the plot lag behind the hand ("stale work queues up"). A
:class:`Coalescer` keeps **one pending slot** instead of a queue:

* ``submit(v)`` stores ``v`` in the slot, replacing whatever was waiting.
* If nothing is running and the last run ended long enough ago, the slot is
  run at once (the first move of a slider feels instant).
* Otherwise a single timer is set on the kernel's event loop for the moment
  the gap has passed; changes arriving meanwhile only overwrite the slot, so
  when the timer fires the newest values are computed, once.
* While a run is under way (e.g. a re-entrant ``submit`` from inside the
  callback), the ``running`` flag makes ``submit`` only fill the slot; the
  running loop picks it up when the callback returns.

The gap after a run is as long as the run took (at least ``min_gap``), so the
kernel spends at most about half its time computing and always gets to read
the messages that arrived meanwhile. Without an event loop (plain Python,
tests) every ``submit`` runs synchronously, unless a ``call_later`` is given.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable


def _running_loop_call_later():
    try:
        return asyncio.get_running_loop().call_later
    except RuntimeError:
        return None


class Coalescer:
    """Call ``func(values)`` for the newest submitted values only.

    Parameters
    ----------
    func : callable
        Called with one submitted value at a time.
    call_later : callable, optional
        ``call_later(delay_s, callback) -> handle`` with ``handle.cancel()``;
        default: the running asyncio loop's ``call_later`` (the kernel's), or
        synchronous calls when no loop is running.
    min_gap : float, optional
        Minimal pause in seconds between two runs.
    clock : callable, optional
        Monotonic clock in seconds (replaceable in tests).

    Examples
    --------
    >>> seen = []
    >>> c = Coalescer(seen.append)
    >>> c.submit(1); c.submit(2)
    >>> seen, c.calls
    ([1, 2], 2)
    """

    def __init__(
        self,
        func: Callable[[object], object],
        *,
        call_later: Callable | None = None,
        min_gap: float = 0.0,
        clock: Callable[[], float] = time.perf_counter,
    ):
        self._func = func
        self._call_later = call_later
        self._min_gap = float(min_gap)
        self._clock = clock
        self._slot: tuple | None = None
        self._running = False
        self._timer = None
        self._ready_at = -float("inf")
        self.calls = 0
        """Number of times ``func`` was called."""
        self.submitted = 0
        """Number of values submitted."""

    @property
    def pending(self) -> bool:
        """Whether values wait to be computed.

        Examples
        --------
        >>> Coalescer(print).pending
        False
        """
        return self._slot is not None

    def submit(self, values) -> None:
        """Offer new values; they replace any values still waiting.

        Parameters
        ----------
        values : object
            Passed to ``func`` unless newer values are submitted first.

        Examples
        --------
        >>> Coalescer(print).submit("now")
        now
        """
        self.submitted += 1
        self._slot = (values,)
        if self._running or self._timer is not None:
            return
        delay = self._ready_at - self._clock()
        call_later = self._call_later or _running_loop_call_later()
        if delay <= 0 or call_later is None:
            self._drain()
        else:
            self._timer = call_later(delay, self._on_timer)

    def flush(self) -> None:
        """Compute waiting values now, without waiting for the timer.

        Examples
        --------
        >>> c = Coalescer(print)
        >>> c.flush()  # nothing waiting: nothing happens
        """
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        if not self._running:
            self._drain()

    def cancel(self) -> None:
        """Drop waiting values and any timer (e.g. when the panel closes).

        Examples
        --------
        >>> c = Coalescer(print)
        >>> c.cancel(); c.pending
        False
        """
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        self._slot = None

    def _on_timer(self) -> None:
        self._timer = None
        if not self._running:
            self._drain()

    def _drain(self) -> None:
        self._running = True
        try:
            while self._slot is not None:
                (values,), self._slot = self._slot, None
                start = self._clock()
                try:
                    self.calls += 1
                    self._func(values)
                finally:
                    end = self._clock()
                    self._ready_at = end + max(self._min_gap, end - start)
        finally:
            self._running = False
