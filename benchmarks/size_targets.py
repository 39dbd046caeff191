"""The thin-toolkit targets of issue 28, measured on the tree as it is.

Run:  .venv/bin/python benchmarks/size_targets.py   (or python3: it needs only the standard library)

Counts, like the issue does:

- ``nlctrl_helpers``: lines of every ``.py`` file (code, docstrings, comments, blank lines);
- ``course/``: the same, for ``nlctrl_helpers/course``;
- files over 800 lines anywhere in the package;
- notebook code: the lines of the code cells of the course notebooks ``notebooks/*.ipynb``
  (the solutions notebooks are not counted);
- pairs of repeated blocks in the package, from the ``duplicates`` command of the developers'
  tool library where it is installed (otherwise the row says it was not measured).

Prints one row per target and ends with one ``ok:``/``OVER:`` line. Exits 2 when a target is
missed, 1 when something could not be measured.
"""

from __future__ import annotations

import json
import pathlib
import re
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "nlctrl_helpers"

#: (name, limit) of each target; a measured value above its limit misses it
TARGETS = {
    "nlctrl_helpers lines": 16_000,
    "course/ lines": 4_000,
    "files over 800 lines": 0,
    "notebook code-cell lines": 4_500,
    "duplicates pairs in the package": 30,
}


def python_lines(folder: pathlib.Path) -> dict[pathlib.Path, int]:
    """Lines of every ``.py`` file below ``folder``."""
    return {
        p: len(p.read_text(encoding="utf-8").splitlines()) for p in sorted(folder.rglob("*.py"))
    }


def notebook_code_lines(folder: pathlib.Path) -> int:
    """Lines of the code cells of ``folder/*.ipynb``."""
    total = 0
    for path in sorted(folder.glob("*.ipynb")):
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            if cell["cell_type"] == "code":
                total += len("".join(cell["source"]).splitlines())
    return total


def duplicate_pairs(folder: pathlib.Path) -> int | None:
    """Pairs ``duplicates`` finds in ``folder``, or None where the command is missing or fails."""
    if shutil.which("duplicates") is None:
        return None
    out = subprocess.run(
        ["duplicates", "--repo", str(folder), "--seconds", "60"],
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout
    if "incomplete:" in out:
        return None
    if out.startswith("no duplicates"):
        return 0
    match = re.match(r"(\d+) pairs? of places", out)
    return int(match.group(1)) if match else None


def main() -> int:
    lines = python_lines(PACKAGE)
    course = {p: n for p, n in lines.items() if "course" in p.relative_to(PACKAGE).parts}
    big = sorted(((n, p) for p, n in lines.items() if n > 800), reverse=True)
    measured = {
        "nlctrl_helpers lines": sum(lines.values()),
        "course/ lines": sum(course.values()),
        "files over 800 lines": len(big),
        "notebook code-cell lines": notebook_code_lines(ROOT / "notebooks"),
        "duplicates pairs in the package": duplicate_pairs(PACKAGE),
    }
    missed, unmeasured = [], []
    for name, limit in TARGETS.items():
        value = measured[name]
        if value is None:
            unmeasured.append(name)
            print(f"{name:>32}: not measured here (no `duplicates` command)   target <= {limit}")
            continue
        verdict = "ok" if value <= limit else "OVER"
        if verdict == "OVER":
            missed.append(f"{name} {value} > {limit}")
        print(f"{name:>32}: {value:>6}   target <= {limit:<6} {verdict}")
    for n, p in big:
        print(f"{'':>34}{p.relative_to(ROOT)} ({n})")
    if missed:
        print("OVER: " + "; ".join(missed))
        return 2
    if unmeasured:
        print("ok: the measured targets hold; not measured: " + ", ".join(unmeasured))
        return 1
    print("ok: every size target of issue 28 holds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
