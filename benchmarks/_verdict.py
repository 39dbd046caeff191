"""The one summary line every benchmark ends with, and its exit status.

``verdict(failed, worst, target_ms, what)`` prints ``NOT MEASURED: ...`` for each failure,
then one line: ``OVER: ...`` with exit status 1 when something could not be measured,
``ok: ...`` (0) or ``OVER: ...`` (2) for the worst figure against its target.
``ratio_verdict`` does the same for scripts with several targets, given the worst figure as
a ratio to its own target.
"""

from __future__ import annotations


def verdict(failed: list[str], worst: tuple[float, str], target_ms: float, what: str) -> int:
    """Print the summary line for ``worst = (ms, where)``; return the exit status."""
    for f in failed:
        print("NOT MEASURED:", f)
    if failed:
        print(f"OVER: {len(failed)} not measured ({failed[0]}); {what} measured {worst[0]:.0f} ms")
        return 1
    word = "ok" if worst[0] <= target_ms else "OVER"
    print(f"{word}: {what} {worst[0]:.0f} ms ({worst[1]}), target {target_ms:.0f} ms")
    return 0 if word == "ok" else 2


def ratio_verdict(failed: list[str], worst: tuple[float, str], missed: int) -> int:
    """Print the summary line for ``worst = (figure / its target, where)``; return the exit status.

    ``missed`` is how many figures are over their targets (shown with the line).
    """
    for f in failed:
        print("NOT MEASURED:", f)
    if failed:
        print(f"OVER: {len(failed)} not measured ({failed[0]}); worst measured: {worst[1]}")
        return 1
    if worst[0] > 1.0:
        print(f"OVER: {missed} target(s) missed; worst {worst[1]} = {worst[0]:.1f}x target")
        return 2
    print(f"ok: every target met; closest {worst[1]} = {worst[0]:.2f}x target")
    return 0
