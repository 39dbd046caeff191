"""A personal copy of the course notebooks that course updates never overwrite.

``python -m nlctrl_helpers my-copy`` (or ``make my-copy``) copies every course
notebook into a personal work folder (``my-work/`` by default, ignored by git).
A notebook already in the work folder is **never** overwritten: if the course
version changed since it was copied, the new version is put next to it as
``<name>.course-update.ipynb`` so the student can compare, and the student's
own file is left alone. A small manifest (``.my-copy.json``) remembers which
course version each copy came from.

Examples
--------
>>> import pathlib, tempfile
>>> course = pathlib.Path(tempfile.mkdtemp()); work = course / "my-work"
>>> _ = (course / "01_intro.ipynb").write_text("{}")
>>> make_personal_copy(course, work).copied
['01_intro.ipynb']
>>> make_personal_copy(course, work).kept
['01_intro.ipynb']
"""

from __future__ import annotations

import hashlib
import json
import pathlib
import shutil
from dataclasses import dataclass, field

__all__ = ["CopyReport", "make_personal_copy", "MANIFEST"]

MANIFEST = ".my-copy.json"
UPDATE_SUFFIX = ".course-update.ipynb"


@dataclass
class CopyReport:
    """What :func:`make_personal_copy` did.

    Attributes
    ----------
    copied : list of str
        Notebooks copied for the first time.
    kept : list of str
        Notebooks already in the work folder, left untouched.
    updates : list of str
        Notebooks whose course version changed; the new version was saved as
        ``<name>.course-update.ipynb`` beside the student's copy.

    Examples
    --------
    >>> print(CopyReport(copied=["a.ipynb"]).summary("my-work"))
    Copied 1 notebook(s) into my-work: a.ipynb
    """

    copied: list[str] = field(default_factory=list)
    kept: list[str] = field(default_factory=list)
    updates: list[str] = field(default_factory=list)

    def summary(self, dest) -> str:
        """Return a short human-readable account.

        Examples
        --------
        >>> CopyReport().summary("w")
        'Nothing to do: w is up to date.'
        """
        lines = []
        if self.copied:
            lines.append(
                f"Copied {len(self.copied)} notebook(s) into {dest}: {', '.join(self.copied)}"
            )
        if self.updates:
            lines.append(
                "The course changed these notebooks since you copied them; your versions are "
                f"untouched and the new ones are beside them as *{UPDATE_SUFFIX}: "
                + ", ".join(self.updates)
            )
        if self.kept and not lines:
            lines.append(f"Nothing to do: {dest} is up to date.")
        return "\n".join(lines) if lines else f"Nothing to do: {dest} is up to date."


def _digest(path: pathlib.Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def make_personal_copy(course_dir, dest_dir) -> CopyReport:
    """Copy the course notebooks into ``dest_dir`` without overwriting anything there.

    Parameters
    ----------
    course_dir : path-like
        Folder with the course notebooks (``notebooks/``).
    dest_dir : path-like
        Personal work folder (created if missing).

    Returns
    -------
    CopyReport
        What was copied, kept, and which course updates were saved beside copies.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> course = pathlib.Path(tempfile.mkdtemp())
    >>> make_personal_copy(course, course / "w").copied
    []
    """
    course = pathlib.Path(course_dir)
    dest = pathlib.Path(dest_dir)
    if not course.is_dir():
        raise ValueError(f"course_dir must be an existing folder, got {str(course)!r}")
    if dest.resolve() == course.resolve():
        raise ValueError("dest_dir must differ from course_dir (the copy must be separate)")
    dest.mkdir(parents=True, exist_ok=True)
    manifest_path = dest / MANIFEST
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    report = CopyReport()
    for src in sorted(course.glob("*.ipynb")):
        target = dest / src.name
        digest = _digest(src)
        if not target.exists():
            shutil.copy2(src, target)
            manifest[src.name] = digest
            report.copied.append(src.name)
            continue
        report.kept.append(src.name)
        if manifest.get(src.name) not in (None, digest):
            shutil.copy2(src, dest / (src.stem + UPDATE_SUFFIX))
            report.updates.append(src.name)
            manifest[src.name] = digest
    manifest_path.write_text(json.dumps(manifest, indent=1, sort_keys=True))
    return report
