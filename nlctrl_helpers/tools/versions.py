r"""The tested-versions table of ``environment.md``, generated rather than hand-written.

Three kinds of row, each between the markers ``<!-- versions:begin -->`` and
``<!-- versions:end -->``:

- the lock (``requirements.txt``): one row per Python range the lock resolves separately,
  read from the lock itself by ``make lock``;
- ``newest`` and ``oldest``: what ``make test-latest`` and ``make test-oldest`` installed,
  recorded by those targets after their suite passed.

Command line (used by the Makefile)::

    python -m nlctrl_helpers.tools.versions lock requirements.txt environment.md
    python -m nlctrl_helpers.tools.versions record newest environment.md "full make test"

Examples
--------
>>> pins = lock_pins(
...     "numpy==2.2.6 ; python_full_version < '3.11'\n"
...     "    --hash=sha256:00\n"
...     "numpy==2.4.6 ; python_full_version >= '3.11'\n"
...     "sympy==1.14.0\n"
... )
>>> pins_for_python(pins, "3.10")["numpy"], pins_for_python(pins, "3.12")["numpy"]
('2.2.6', '2.4.6')
"""

from __future__ import annotations

import argparse
import datetime
import importlib.metadata
import pathlib
import re
import sys

from packaging.markers import Marker

__all__ = ["KEY_PACKAGES", "lock_pins", "pins_for_python", "lock_rows", "update_table", "main"]

#: the packages the table shows (the course's direct runtime dependencies, and the linter)
KEY_PACKAGES = (
    "numpy",
    "scipy",
    "sympy",
    "control",
    "matplotlib",
    "ipywidgets",
    "ipympl",
    "jupyterlab",
    "threadpoolctl",
    "ruff",
)
BEGIN, END = "<!-- versions:begin -->", "<!-- versions:end -->"
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)\s*(?:;\s*([^\\]+?))?\s*\\?\s*$")
#: Python minors the lock is read for; the lock's own forks decide which rows differ
_PYTHONS = ("3.10", "3.11", "3.12", "3.13", "3.14")


def _canon(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def lock_pins(text: str) -> list[tuple[str, str, str | None]]:
    r"""Read ``(name, version, marker)`` from a hashed, compiled requirements file.

    Examples
    --------
    >>> lock_pins("six==1.16.0 \\\n    --hash=sha256:ab\n")
    [('six', '1.16.0', None)]
    """
    pins = []
    for line in text.splitlines():
        match = _PIN.match(line.strip())
        if match:
            pins.append((_canon(match.group(1)), match.group(2), match.group(3)))
    return pins


def pins_for_python(pins, python: str) -> dict[str, str]:
    """Select the pins that apply on Python ``python`` (``"3.11"``), on Linux.

    Examples
    --------
    >>> pins_for_python([("a", "1", "python_full_version < '3.11'"), ("a", "2", None)], "3.12")
    {'a': '2'}
    """
    env = {
        "python_version": python,
        "python_full_version": python + ".0",
        "sys_platform": "linux",
        "platform_system": "Linux",
        "os_name": "posix",
        "platform_machine": "x86_64",
        "implementation_name": "cpython",
        "platform_python_implementation": "CPython",
    }
    chosen = {}
    for name, version, marker in pins:
        if marker is None or Marker(marker).evaluate(env):
            chosen[name] = version
    return chosen


def _row(label: str, python: str, versions: dict, result: str) -> str:
    cells = [label, python] + [versions.get(name) or "-" for name in KEY_PACKAGES] + [result]
    return "| " + " | ".join(cells) + " |"


def _header() -> list[str]:
    names = ["environment", "Python", *KEY_PACKAGES, "result"]
    return ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]


def lock_rows(text: str, ci_python: str) -> list[str]:
    r"""Make the lock's table rows: one per range of Python minors sharing one version set.

    Examples
    --------
    >>> rows = lock_rows("numpy==2.2.6\n    --hash=sha256:00\n", "3.11")
    >>> rows[0].split(" | ")[:3]
    ['| lock', '3.10-3.14', '2.2.6']
    """
    pins = lock_pins(text)
    groups: list[tuple[list[str], dict]] = []
    for python in _PYTHONS:
        chosen = pins_for_python(pins, python)
        shown = {name: chosen.get(name) for name in KEY_PACKAGES}
        if groups and groups[-1][1] == shown:
            groups[-1][0].append(python)
        else:
            groups.append(([python], shown))
    rows = []
    for pythons, shown in groups:
        span = pythons[0] if len(pythons) == 1 else f"{pythons[0]}-{pythons[-1]}"
        tested = ci_python in pythons
        result = "`make test` in CI" if tested else "resolved by the lock, not run in CI"
        rows.append(_row("lock", span, shown, result))
    return rows


def _installed() -> dict[str, str | None]:
    found = {}
    for name in KEY_PACKAGES:
        try:
            found[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            found[name] = None
    return found


def update_table(markdown: str, *, lock: list[str] | None = None, record=None) -> str:
    r"""Rewrite the generated table in ``markdown``.

    ``lock`` replaces the lock rows; ``record = (label, python, versions, result)``
    replaces (or adds) the row whose first cell is ``label``.

    Examples
    --------
    >>> md = f"a\n{BEGIN}\n{END}\nb"
    >>> out = update_table(md, record=("newest", "3.11.7", {"numpy": "2.4.6"}, "ok"))
    >>> [line.split(" | ")[:3] for line in out.splitlines() if line.startswith("| newest")]
    [['| newest', '3.11.7', '2.4.6']]
    """
    if BEGIN not in markdown or END not in markdown:
        raise ValueError(f"markdown: the table markers {BEGIN} and {END} are missing")
    head, rest = markdown.split(BEGIN, 1)
    body, tail = rest.split(END, 1)
    rows = [line for line in body.strip().splitlines() if line.startswith("| ")][1:]
    old_lock = [r for r in rows if r.startswith("| lock |")]
    others = {r.split(" | ")[0][2:]: r for r in rows if not r.startswith("| lock |")}
    if record is not None:
        label, python, versions, result = record
        others[label] = _row(label, python, versions, result)
    table = _header() + (lock if lock is not None else old_lock)
    table += [others[k] for k in ("newest", "oldest") if k in others]
    table += [v for k, v in others.items() if k not in ("newest", "oldest")]
    return head + BEGIN + "\n" + "\n".join(table) + "\n" + END + tail


def main(argv=None) -> int:
    r"""Command line: ``lock LOCK MD`` or ``record LABEL MD RESULT``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> md = pathlib.Path(tempfile.mkdtemp()) / "environment.md"
    >>> _ = md.write_text(f"{BEGIN}\n{END}\n")
    >>> main(["record", "newest", str(md), "full make test"])
    updated ...environment.md
    0
    >>> md.read_text().splitlines()[3].startswith("| newest |")
    True
    """
    parser = argparse.ArgumentParser(prog="python -m nlctrl_helpers.tools.versions")
    sub = parser.add_subparsers(dest="command", required=True)
    lk = sub.add_parser("lock", help="write the lock rows from a compiled lock file")
    lk.add_argument("lock")
    lk.add_argument("markdown")
    lk.add_argument("--ci-python", default="3.11", help="the Python minor CI runs")
    rec = sub.add_parser("record", help="record this interpreter's versions as a row")
    rec.add_argument("label")
    rec.add_argument("markdown")
    rec.add_argument("result")
    args = parser.parse_args(argv)
    md_path = pathlib.Path(args.markdown)
    text = md_path.read_text()
    if args.command == "lock":
        rows = lock_rows(pathlib.Path(args.lock).read_text(), args.ci_python)
        new = update_table(text, lock=rows)
    else:
        python = ".".join(map(str, sys.version_info[:3]))
        result = f"{args.result}, {datetime.date.today().isoformat()}"
        new = update_table(text, record=(args.label, python, _installed(), result))
    md_path.write_text(new)
    print(f"updated {md_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
