"""Command line of the course.

``python -m nlctrl_helpers my-copy [--dest my-work] [--course notebooks]``
    copy the notebooks into a personal work folder (never overwritten);
``python -m nlctrl_helpers html [--out build/html]``
    execute the notebooks on a temporary copy and render the static HTML book;
``python -m nlctrl_helpers errata``
    print the errata page (Markdown).
``python -m nlctrl_helpers api``
    print the API page (Markdown): every public name, its signature and first line.

Examples
--------
>>> main(["--help"])  # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import pathlib
import sys

from nlctrl_helpers.tools.mycopy import make_personal_copy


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
    web = sub.add_parser("html", help="build the book: executed notebooks, rendered by Sphinx")
    web.add_argument("--course", default="notebooks", help="course notebooks folder")
    web.add_argument("--out", default="build/html", help="output folder")
    web.add_argument("--repo-url", default="", help="https://github.com/<owner>/<repo>")
    web.add_argument("--branch", default="main", help="branch the launch links open")
    web.add_argument("--hub-url", default="", help="the class's JupyterHub (nbgitpuller link)")
    sub.add_parser("errata", help="print the errata page (Markdown)")
    sub.add_parser("api", help="print the API page of the public names (Markdown)")
    args = parser.parse_args(argv)
    if args.command == "my-copy":
        report = make_personal_copy(pathlib.Path(args.course), pathlib.Path(args.dest))
        print(report.summary(args.dest))
        return 0
    if args.command == "api":
        from nlctrl_helpers.tools.api import api_markdown

        sys.stdout.write(api_markdown())
        return 0
    if args.command == "errata":
        from nlctrl_helpers.tools.publish import errata_markdown

        sys.stdout.write(errata_markdown())
        return 0
    from nlctrl_helpers.tools.publish import PLACEHOLDER_REPO, build_site, check_site

    repo_url = args.repo_url or PLACEHOLDER_REPO
    if not args.repo_url:
        print(f"note: launch buttons point at {repo_url}; set REPO_URL=... (make html) to fix them")
    built = build_site(
        args.course, args.out, repo_url=repo_url, branch=args.branch, hub_url=args.hub_url
    )
    for stem, seconds in built.seconds.items():
        print(f"executed {stem:32s} {seconds:6.1f} s")
    checked = check_site(args.course, args.out)
    for problem in checked.problems:
        print("PROBLEM:", problem)
    print(f"{len(checked.pages)} pages in {args.out}: {'ok' if checked.ok else 'FAILED'}")
    return 0 if checked.ok else 1
