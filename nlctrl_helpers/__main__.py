"""Command line: ``python -m nlctrl_helpers my-copy [--dest my-work] [--course notebooks]``.

Examples
--------
>>> main(["--help"])  # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import pathlib
import sys

from .mycopy import make_personal_copy


def main(argv=None) -> int:
    """Run the command line.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> main(["my-copy", "--course", str(d), "--dest", str(d / "w")])
    Nothing to do: ... is up to date.
    0
    """
    parser = argparse.ArgumentParser(prog="python -m nlctrl_helpers")
    sub = parser.add_subparsers(dest="command", required=True)
    cp = sub.add_parser("my-copy", help="copy the notebooks into your own work folder")
    cp.add_argument("--course", default="notebooks", help="course notebooks folder")
    cp.add_argument("--dest", default="my-work", help="your work folder (never overwritten)")
    args = parser.parse_args(argv)
    report = make_personal_copy(pathlib.Path(args.course), pathlib.Path(args.dest))
    print(report.summary(args.dest))
    return 0


if __name__ == "__main__":
    sys.exit(main())
