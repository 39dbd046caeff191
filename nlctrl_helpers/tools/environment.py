"""Check the software environment a notebook runs in.

Examples
--------
>>> report = environment_report()
>>> report.python_ok
True
"""

from __future__ import annotations

import importlib.metadata
import re
import sys
from dataclasses import dataclass, field

__all__ = ["EnvironmentReport", "environment_report", "REQUIRED"]

#: distribution name -> oldest version the course is tested with
REQUIRED = {
    "numpy": "1.26",
    "scipy": "1.11",
    "sympy": "1.13",
    "control": "0.10.1",
    "matplotlib": "3.8",
    "ipywidgets": "8.1",
    "ipympl": "0.9.3",
}


def _version_tuple(text: str) -> tuple[int, ...]:
    parts = []
    for piece in text.split("."):
        match = re.match(r"\d+", piece)
        if not match:
            break
        parts.append(int(match.group()))
        if match.end() != len(piece):  # a suffix such as "rc1": stop here
            break
    return tuple(parts)


@dataclass
class EnvironmentReport:
    """Versions found and the problems they cause, if any.

    Attributes
    ----------
    python : str
        Python version.
    python_ok : bool
        Whether Python is >= 3.10.
    versions : dict
        Installed version (or None) of each package in :data:`REQUIRED`.
    problems : list of str
        Human-readable problems with a fix for each.

    Examples
    --------
    >>> environment_report().ok in (True, False)
    True
    """

    python: str
    python_ok: bool
    versions: dict[str, str | None] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when nothing needs fixing."""
        return self.python_ok and not self.problems

    def to_markdown(self) -> str:
        """Render the report as a small Markdown table.

        Examples
        --------
        >>> environment_report().to_markdown().splitlines()[0]
        '| package | installed | needed |'
        """
        rows = ["| package | installed | needed |", "|---|---|---|"]
        rows.append(f"| Python | {self.python} | >= 3.10 |")
        for name, need in REQUIRED.items():
            rows.append(f"| {name} | {self.versions.get(name) or 'missing'} | >= {need} |")
        verdict = (
            "All good." if self.ok else "Problems:\n\n" + "\n".join(f"- {p}" for p in self.problems)
        )
        return "\n".join(rows) + "\n\n" + verdict

    def _repr_markdown_(self) -> str:
        return self.to_markdown()


def environment_report() -> EnvironmentReport:
    """Collect package versions and say what (if anything) to fix.

    Returns
    -------
    EnvironmentReport
        The report; it renders as a table in a notebook.

    Examples
    --------
    >>> "numpy" in environment_report().versions
    True
    """
    py = ".".join(map(str, sys.version_info[:3]))
    report = EnvironmentReport(python=py, python_ok=sys.version_info >= (3, 10))
    if not report.python_ok:
        report.problems.append(f"Python {py} is too old: use Python 3.10 or newer.")
    for name, need in REQUIRED.items():
        try:
            have = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            report.versions[name] = None
            report.problems.append(
                f"{name} is not installed in this kernel: run `make lab` from the course folder, "
                "or pick the kernel of the course's .venv (Kernel > Change Kernel)."
            )
            continue
        report.versions[name] = have
        if _version_tuple(have) < _version_tuple(need):
            report.problems.append(f"{name} {have} is older than {need}: upgrade it.")
    return report
