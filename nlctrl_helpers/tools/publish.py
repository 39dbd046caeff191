"""Publish the course as a book: executed notebooks rendered by Sphinx (Jupyter Book's engine).

``python -m nlctrl_helpers html`` (or ``make html``) executes every notebook on a temporary
copy (the repository is never written to), turns each live panel into the picture of its
initial plot with a note, tags the cells so the page reads like a book (set-up and
verification cells collapsed), and builds a Sphinx site with myst-nb and the
sphinx-book-theme under ``build/html/``: navigation in the notes' order, a contents sidebar
per page, full-text search, maths typeset by a bundled copy of MathJax (no network needed),
and launch buttons (JupyterHub via nbgitpuller, Binder, Colab) on every notebook page.
:func:`check_site` then verifies that every page exists and shows no error.

What this module adds to Sphinx is only what no book tool does: running the course's own
checks on the executed notebooks, the panel pictures, the cell tags, and the errata page.

Examples
--------
>>> [nb for nb, _ in NOTES_ORDER][:2]
['00_start_here', '01_beyond_nominal_design']
"""

from __future__ import annotations

import json
import pathlib
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from urllib.parse import urlencode

__all__ = [
    "NOTES_ORDER",
    "SiteReport",
    "static_outputs",
    "build_site",
    "check_site",
    "errata_markdown",
    "launch_links",
    "tag_for_book",
    "beyond_markdown",
    "api_markdown",
]

#: notebook stem -> notes section it follows, in the notes' order
NOTES_ORDER = [
    ("00_start_here", "how to use the course"),
    ("01_beyond_nominal_design", "notes section 1"),
    ("02_optimisation_and_mpc", "notes section 2"),
    ("03_adaptive_control", "notes section 3"),
    ("04_lyapunov_stability", "notes sections 4.1-4.5"),
    ("05_backstepping", "notes sections 4.6.1-4.6.2"),
    ("06_wheeled_robot", "notes section 4.6.3"),
    ("07_visual_servoing", "notes section 4.6.4"),
    ("08_toolkit", "notes sections 4.1-4.5, on textbook problems beyond the notes"),
]

WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
PANEL_NOTE = "(interactive panel: run the notebook in JupyterLab to move the sliders)"
LIVE_NOTE = (
    "*The picture above is this panel's initial state. To move its sliders, open the notebook "
    "live: the rocket button at the top of the page launches it on JupyterHub, Binder or Colab.*"
)
#: where the launch buttons point unless told otherwise (``make html REPO_URL=...``)
PLACEHOLDER_REPO = "https://github.com/OWNER/nlctrl"


def static_outputs(nb, *, live_note: bool = False) -> int:
    """Replace live widget outputs by their static picture, in place.

    A panel's output carries both the widget view and an ``image/png`` of its
    current figure; a static page cannot run the widget, so the widget view is
    dropped and the picture stays (followed by a short note when ``live_note``).
    Widget outputs without a picture become a short note. Returns the number of
    outputs changed.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> out = nbformat.v4.new_output("display_data", data={WIDGET_MIME: {}, "image/png": "AA=="})
    >>> nb.cells.append(nbformat.v4.new_code_cell("panel", outputs=[out]))
    >>> static_outputs(nb, live_note=True), sorted(nb.cells[0].outputs[0].data)
    (1, ['image/png'])
    >>> nb.cells[0].outputs[1].data["text/markdown"] == LIVE_NOTE
    True
    """
    import nbformat

    changed = 0
    for cell in nb.cells:
        outputs = []
        for out in cell.get("outputs", []):
            outputs.append(out)
            data = out.get("data", {})
            if WIDGET_MIME not in data:
                continue
            del data[WIDGET_MIME]
            if not any(k.startswith("image/") for k in data):
                data.clear()
                data["text/plain"] = PANEL_NOTE
            else:
                data.pop("text/plain", None)
                if live_note:
                    note = nbformat.v4.new_output("display_data", data={"text/markdown": LIVE_NOTE})
                    outputs.append(note)
            changed += 1
        if "outputs" in cell:
            cell["outputs"] = outputs
    nb.metadata.pop("widgets", None)
    return changed


def _is_verification(source: str) -> bool:
    lines = [ln for ln in source.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    starts = [ln for ln in lines if not ln.startswith((" ", "\t", ")", "]", "}"))]
    return bool(starts) and all(ln.startswith("assert") for ln in starts)


def tag_for_book(nb) -> dict:
    r"""Tag the cells of an executed notebook so that its page reads like a book, in place.

    The first code cell (the imports) shows collapsed (``hide-input``); cells that only
    ``assert`` (the checks) are collapsed with their output (``hide-cell``). Returns the
    count of each tag added.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> nb.cells = [nbformat.v4.new_code_cell("import numpy as np"),
    ...             nbformat.v4.new_code_cell("x = np.ones(2)"),
    ...             nbformat.v4.new_code_cell("# the check\nassert x.sum() == 2")]
    >>> tag_for_book(nb)
    {'hide-input': 1, 'hide-cell': 1}
    >>> [c.metadata.get("tags", []) for c in nb.cells]
    [['hide-input'], [], ['hide-cell']]
    """
    counts = {"hide-input": 0, "hide-cell": 0}
    code = [c for c in nb.cells if c.cell_type == "code"]
    for i, cell in enumerate(code):
        tag = "hide-input" if i == 0 else "hide-cell" if _is_verification(cell.source) else None
        if tag is None:
            continue
        tags = cell.metadata.setdefault("tags", [])
        if tag not in tags:
            tags.append(tag)
            counts[tag] += 1
    return counts


def launch_links(notebook: str, *, repo_url: str, branch: str = "main", hub_url: str = "") -> dict:
    """Make the launch links of one course notebook: JupyterHub (nbgitpuller), Binder, Colab.

    The same patterns as environment.md documents, and as the book theme's launch buttons
    build (a test compares them with the built pages).

    Parameters
    ----------
    notebook : str
        Path of the notebook inside the repository, e.g. ``"notebooks/05_backstepping.ipynb"``.
    repo_url : str
        ``https://github.com/<owner>/<repo>``.
    branch : str
        The branch the links open.
    hub_url : str
        The class's JupyterHub (``https://hub.example.edu``); no JupyterHub link when empty.

    Examples
    --------
    >>> links = launch_links("notebooks/05_backstepping.ipynb",
    ...                      repo_url="https://github.com/uni/nlctrl", hub_url="https://hub.uni.edu")
    >>> links["binder"]
    'https://mybinder.org/v2/gh/uni/nlctrl/main?urlpath=lab/tree/notebooks/05_backstepping.ipynb'
    >>> links["colab"]
    'https://colab.research.google.com/github/uni/nlctrl/blob/main/notebooks/05_backstepping.ipynb'
    >>> links["jupyterhub"].split("?")[0]
    'https://hub.uni.edu/hub/user-redirect/git-pull'
    """
    match = re.fullmatch(r"https://github\.com/([^/]+)/([^/]+?)/?", repo_url)
    if not match:
        raise ValueError(
            f"repo_url must look like https://github.com/<owner>/<repo>, not {repo_url!r}"
        )
    if not notebook.endswith(".ipynb") or notebook.startswith("/"):
        raise ValueError(f"notebook must be a relative path to an .ipynb file, not {notebook!r}")
    org, repo = match.groups()
    links = {
        "binder": f"https://mybinder.org/v2/gh/{org}/{repo}/{branch}?urlpath=lab/tree/{notebook}",
        "colab": f"https://colab.research.google.com/github/{org}/{repo}/blob/{branch}/{notebook}",
    }
    if hub_url:
        query = urlencode(
            {"repo": repo_url, "urlpath": f"lab/tree/{repo}/{notebook}", "branch": branch}
        )
        links["jupyterhub"] = f"{hub_url.rstrip('/')}/hub/user-redirect/git-pull?{query}"
    return links


def _title(nb, fallback: str) -> str:
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return fallback


def errata_markdown() -> str:
    """Return the errata page as Markdown: the errata table, then the "beyond the notes" table.

    Examples
    --------
    >>> errata_markdown().startswith("# Errata of the course notes")
    True
    """
    from nlctrl_helpers.errata import errata, errata_table

    n_err, n_beyond = len(errata("erratum")), len(errata("beyond"))
    return (
        "# Errata of the course notes\n\n"
        f"This page has **{n_err} errata** and **{n_beyond} notes on going beyond the notes**, "
        "in two separate tables.\n\n"
        "* An **erratum** is a place where the notes are wrong: a false equation, sign or "
        "index, or a claim their argument does not give. Its unit test (last column, in "
        "`tests/`) states the printed claim and the correction as code and shows, on a "
        "concrete case, the printed one false and the corrected one true; the notebook of "
        "that section shows it in an orange Erratum box with an assert cell.\n"
        "* A **beyond the notes** row is *not* an error: the notes are right but stop short "
        "(for example they prove stability, and convergence needs LaSalle). The notebooks "
        'show these in blue "Beyond the notes" boxes.\n\n'
        "Every row ends with its verdict: the one-line reason it is of its kind.\n\n"
        "This file is generated: `python -m nlctrl_helpers errata > errata.md` "
        "(a test checks it is up to date).\n\n"
        f"## Errata ({n_err})\n\n" + errata_table(kind="erratum") + "\n\n"
        f"## Beyond the notes ({n_beyond}): the notes are right here\n\n"
        + errata_table(kind="beyond")
        + "\n"
    )


def beyond_markdown() -> str:
    """Return the book's "Beyond the notes" page: the rows where the notes are right but stop short.

    Examples
    --------
    >>> beyond_markdown().startswith("# Beyond the notes")
    True
    """
    from nlctrl_helpers.errata import errata, errata_table

    return (
        "# Beyond the notes\n\n"
        f"These {len(errata('beyond'))} places are **not errors**: the notes are right, and the "
        "notebooks go one step further (for example the notes prove stability, and convergence "
        "needs LaSalle's principle). The notebooks show each in a blue box; the errors of the "
        "notes are on the [errata page](errata.md).\n\n" + errata_table(kind="beyond") + "\n"
    )


def api_markdown() -> str:
    """Return the API page (every public name of the package), as :mod:`.api` writes it.

    Examples
    --------
    >>> api_markdown().startswith("#")
    True
    """
    from nlctrl_helpers.tools.api import api_markdown as _api

    return _api()


@dataclass
class SiteReport:
    """What :func:`build_site` produced and what :func:`check_site` found.

    Attributes
    ----------
    pages : list of pathlib.Path
        The HTML pages written.
    problems : list of str
        Missing pages, error outputs, stderr output (empty when all is well).
    seconds : dict
        Execution time per notebook.

    Examples
    --------
    >>> SiteReport().ok
    True
    """

    pages: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when no problem was found."""
        return not self.problems


def _notebook_problems(nb, name: str) -> list[str]:
    problems = []
    for i, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            if out.get("output_type") == "error":
                problems.append(f"{name}: cell {i} raised {out.get('ename')}: {out.get('evalue')}")
            elif out.get("output_type") == "stream" and out.get("name") == "stderr":
                problems.append(f"{name}: cell {i} wrote to stderr: {out.get('text', '')[:200]}")
    return problems


def _index_md(entries) -> str:
    toc = "\n".join(stem for stem, _title, _section in entries)
    rows = "\n".join(f"- [{title}]({stem}.ipynb) ({section})" for stem, title, section in entries)
    return f"""# nlctrl: a nonlinear-control course companion

The notebooks of the course, executed, in the order of the course notes. Each page shows
its panels as their initial picture; the launch button at the top of a notebook page opens it
live (JupyterHub, Binder or Colab) to move the sliders and answer the exercises.

{rows}

The notes contain mistakes: the [errata page](errata.md) lists them with their corrections;
[beyond the notes](beyond.md) lists where the notes are right but stop short, and the
[toolkit's API](api.md) lists every public function of the package for homework on new systems.

```{{toctree}}
:hidden:
:maxdepth: 1
:caption: Notebooks

{toc}
```

```{{toctree}}
:hidden:
:caption: Reference

errata
beyond
api
```
"""


_CONF = """# Sphinx configuration of the course book, written by nlctrl_helpers.tools.publish.
project = "nlctrl"
author = "nlctrl developers"
extensions = ["myst_nb", "sphinx-mathjax-offline"]
myst_enable_extensions = ["dollarmath", "amsmath"]
nb_execution_mode = "off"  # executed (and checked) by nlctrl_helpers before the build
nb_output_stderr = "show"
nb_render_markdown_format = "myst"  # markdown outputs (erratum boxes) get $maths$ too
smartquotes = False  # a prime in x'Px must stay a prime
exclude_patterns = ["_build", "**.ipynb_checkpoints"]
html_theme = "sphinx_book_theme"
html_title = "nlctrl: nonlinear control"
html_theme_options = {theme!r}
"""


def _theme_options(repo_url: str, branch: str, hub_url: str) -> dict:
    launch = {
        "binderhub_url": "https://mybinder.org",
        "colab_url": "https://colab.research.google.com",
        "notebook_interface": "jupyterlab",
    }
    if hub_url:
        launch["jupyterhub_url"] = hub_url.rstrip("/")
    return {
        "repository_url": repo_url,
        "repository_branch": branch,
        "path_to_docs": "notebooks",
        "use_repository_button": True,
        "launch_buttons": launch,
        "show_toc_level": 2,
    }


def build_site(
    notebooks_dir,
    out_dir,
    *,
    timeout: float = 300.0,
    repo_url: str = PLACEHOLDER_REPO,
    branch: str = "main",
    hub_url: str = "",
) -> SiteReport:
    """Execute every course notebook on a temporary copy and build the book with Sphinx.

    Parameters
    ----------
    notebooks_dir : path-like
        The course notebooks (``notebooks/``); they are copied, never modified.
    out_dir : path-like
        Output folder (created; existing pages are replaced).
    timeout : float
        Per-cell execution timeout in seconds.
    repo_url, branch, hub_url : str
        Where the launch buttons point (see :func:`launch_links`).

    Returns
    -------
    SiteReport
        Pages written, execution times, and problems (call :func:`check_site`
        for the final verdict).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> empty = pathlib.Path(tempfile.mkdtemp())
    >>> report = build_site(empty, empty / "out")  # doctest: +SKIP
    >>> sorted(p.name for p in report.pages)  # doctest: +SKIP
    ['api.html', 'beyond.html', 'errata.html', 'index.html']

    (Not run as a doctest: a Sphinx build takes about a minute of CPU, and
    ``tests/tools/test_publish.py`` builds a small course the same way.)
    """
    import sys
    import time

    import nbformat
    from nbclient import NotebookClient

    launch_links("notebooks/x.ipynb", repo_url=repo_url, branch=branch, hub_url=hub_url)
    src = pathlib.Path(notebooks_dir)
    out = pathlib.Path(out_dir)
    report = SiteReport()
    entries = []
    order = {stem: i for i, (stem, _) in enumerate(NOTES_ORDER)}
    sections = dict(NOTES_ORDER)
    stems = sorted((p.stem for p in src.glob("*.ipynb")), key=lambda s: (order.get(s, 99), s))
    # the Sphinx sources stay beside the site (``<out>-src``), to rebuild or inspect
    book = out.parent / f"{out.name}-src"
    if book.exists():
        shutil.rmtree(book)
    book.mkdir(parents=True)
    with tempfile.TemporaryDirectory(prefix="nlctrl-book-") as tmp:
        work = pathlib.Path(tmp) / "run"
        work.mkdir()
        for stem in stems:
            shutil.copy2(src / f"{stem}.ipynb", work / f"{stem}.ipynb")
        for stem in stems:
            nb = nbformat.read(work / f"{stem}.ipynb", as_version=4)
            start = time.perf_counter()
            client = NotebookClient(
                nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": work}}
            )
            try:
                client.execute()
            except Exception as exc:  # keep going: the page shows the error, the check fails
                report.problems.append(f"{stem}: execution failed: {type(exc).__name__}")
            report.seconds[stem] = time.perf_counter() - start
            report.problems += _notebook_problems(nb, stem)
            static_outputs(nb, live_note=True)
            tag_for_book(nb)
            nbformat.write(nb, book / f"{stem}.ipynb")
            entries.append((stem, _title(nb, stem), sections.get(stem, "")))
        (book / "errata.md").write_text(errata_markdown(), encoding="utf-8")
        (book / "beyond.md").write_text(beyond_markdown(), encoding="utf-8")
        (book / "api.md").write_text(api_markdown(), encoding="utf-8")
        (book / "index.md").write_text(_index_md(entries), encoding="utf-8")
        theme = _theme_options(repo_url, branch, hub_url)
        (book / "conf.py").write_text(_CONF.format(theme=theme), encoding="utf-8")
        if out.exists():
            shutil.rmtree(out)
        cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-q", "-n", str(book), str(out)]
        cmd += ["-d", str(pathlib.Path(tmp) / "doctrees")]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            report.problems.append(f"sphinx-build failed: {run.stderr.strip()[-2000:]}")
        for line in run.stderr.splitlines():
            if "WARNING" in line or "ERROR" in line:
                report.problems.append(f"sphinx: {line.strip()}")
    out.mkdir(parents=True, exist_ok=True)
    (out / "build-report.json").write_text(
        json.dumps(
            {
                "seconds": report.seconds,
                "problems": report.problems,
                "launch": {"repo_url": repo_url, "branch": branch, "hub_url": hub_url},
            },
            indent=1,
        )
    )
    report.pages = [out / f"{stem}.html" for stem in stems]
    report.pages += [out / n for n in ("index.html", "errata.html", "beyond.html", "api.html")]
    return report


_ERROR_MARKERS = (
    re.compile(r'class="[^"]*\boutput stderr\b'),
    re.compile(r'class="[^"]*\boutput traceback\b'),
    re.compile(r"Traceback \(most recent call last\)"),
)


def check_site(notebooks_dir, out_dir) -> SiteReport:
    """Check that every notebook has a page, and no page shows an error or stderr output.

    Parameters
    ----------
    notebooks_dir : path-like
        The course notebooks.
    out_dir : path-like
        The built site.

    Returns
    -------
    SiteReport
        ``problems`` lists what is wrong; ``ok`` is True when nothing is.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> check_site(d, d / "none").problems[:2]
    ['missing page: index.html', 'missing page: errata.html']
    """
    src = pathlib.Path(notebooks_dir)
    out = pathlib.Path(out_dir)
    report = SiteReport()
    expected = [f"{p.stem}.html" for p in sorted(src.glob("*.ipynb"))] + [
        "index.html",
        "errata.html",
        "beyond.html",
        "api.html",
    ]
    index = (
        (out / "index.html").read_text(encoding="utf-8") if (out / "index.html").exists() else ""
    )
    for name in expected:
        page = out / name
        if not page.exists():
            report.problems.append(f"missing page: {name}")
            continue
        report.pages.append(page)
        text = page.read_text(encoding="utf-8")
        for marker in _ERROR_MARKERS:
            if marker.search(text):
                report.problems.append(f"{name}: shows an error or stderr output")
                break
        if name != "index.html" and f'href="{name}"' not in index:
            report.problems.append(f"index.html does not link {name}")
    built = out / "build-report.json"
    if built.exists():
        report.problems += json.loads(built.read_text()).get("problems", [])
    return report
