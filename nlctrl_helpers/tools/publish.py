"""Render the course as a static HTML book that reads without a kernel.

``python -m nlctrl_helpers html`` (or ``make html``) executes every notebook on a
temporary copy (the repository is never written to), turns each live panel into
the picture of its initial plot, and writes one HTML page per notebook, an index
page in the notes' order and the errata page, under ``build/html/``.
:func:`check_site` then verifies that every page exists and shows no error.

Examples
--------
>>> [nb for nb, _ in NOTES_ORDER][:2]
['00_start_here', '01_beyond_nominal_design']
"""

from __future__ import annotations

import html
import json
import pathlib
import re
import shutil
import tempfile
from dataclasses import dataclass, field

__all__ = [
    "NOTES_ORDER",
    "SiteReport",
    "static_outputs",
    "build_site",
    "check_site",
    "errata_markdown",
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


def static_outputs(nb) -> int:
    """Replace live widget outputs by their static picture, in place.

    A panel's output carries both the widget view and an ``image/png`` of its
    current figure; a static page cannot run the widget, so the widget view is
    dropped and the picture stays. Widget outputs without a picture become a
    short note. Returns the number of outputs changed.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook()
    >>> out = nbformat.v4.new_output("display_data", data={WIDGET_MIME: {}, "image/png": "AA=="})
    >>> nb.cells.append(nbformat.v4.new_code_cell("panel", outputs=[out]))
    >>> static_outputs(nb), sorted(nb.cells[0].outputs[0].data)
    (1, ['image/png'])
    """
    changed = 0
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if WIDGET_MIME not in data:
                continue
            del data[WIDGET_MIME]
            if not any(k.startswith("image/") for k in data):
                data.clear()
                data["text/plain"] = PANEL_NOTE
            else:
                data.pop("text/plain", None)
            changed += 1
    nb.metadata.pop("widgets", None)
    return changed


def _title(nb, fallback: str) -> str:
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return fallback


def errata_markdown() -> str:
    """Return the errata page as Markdown (the table of :mod:`nlctrl_helpers.errata`).

    Examples
    --------
    >>> errata_markdown().startswith("# Errata of the course notes")
    True
    """
    from nlctrl_helpers.errata import all_errata, errata_table

    n = len(all_errata())
    return (
        "# Errata of the course notes\n\n"
        f"The course notes contain mistakes. These {n} are the ones the notebooks rely on; each "
        "correction is proved by the unit test named in the last column (in `tests/`), and the "
        "notebook of that section shows it in an Erratum box with an assert cell.\n\n"
        "This file is generated: `python -m nlctrl_helpers errata > errata.md` "
        "(a test checks it is up to date).\n\n" + errata_table() + "\n"
    )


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


def _index_page(entries) -> str:
    rows = "\n".join(
        f'<li><a href="{html.escape(page)}">{html.escape(title)}</a> '
        f'<span class="section">({html.escape(section)})</span></li>'
        for page, title, section in entries
    )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>nlctrl: a nonlinear-control course companion</title>
<style>body{{font-family:sans-serif;max-width:50em;margin:2em auto;line-height:1.5}}
.section{{color:#666}}</style></head>
<body><h1>nlctrl: a nonlinear-control course companion</h1>
<p>The notebooks of the course, executed, in the order of the course notes.
Panels show their initial
plot here; open the notebooks in JupyterLab to move the sliders.</p>
<ol class="notebooks">
{rows}
</ol>
<p><a href="errata.html">Errata of the course notes</a></p>
</body></html>
"""


def build_site(notebooks_dir, out_dir, *, timeout: float = 300.0) -> SiteReport:
    """Execute every course notebook on a temporary copy and render the static site.

    Parameters
    ----------
    notebooks_dir : path-like
        The course notebooks (``notebooks/``); they are copied, never modified.
    out_dir : path-like
        Output folder (created; existing pages are replaced).
    timeout : float
        Per-cell execution timeout in seconds.

    Returns
    -------
    SiteReport
        Pages written, execution times, and problems (call :func:`check_site`
        for the final verdict).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> empty = pathlib.Path(tempfile.mkdtemp())
    >>> build_site(empty, empty / "out").pages[-1].name
    'errata.html'
    """
    import time

    import nbformat
    from nbclient import NotebookClient
    from nbconvert import HTMLExporter

    src = pathlib.Path(notebooks_dir)
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    exporter = HTMLExporter(template_name="lab")
    report = SiteReport()
    entries = []
    order = {stem: i for i, (stem, _) in enumerate(NOTES_ORDER)}
    sections = dict(NOTES_ORDER)
    stems = sorted((p.stem for p in src.glob("*.ipynb")), key=lambda s: (order.get(s, 99), s))
    with tempfile.TemporaryDirectory(prefix="nlctrl-html-") as tmp:
        work = pathlib.Path(tmp)
        for stem in stems:
            shutil.copy2(src / f"{stem}.ipynb", work / f"{stem}.ipynb")
        for stem in stems:
            nb = nbformat.read(work / f"{stem}.ipynb", as_version=4)
            start = time.perf_counter()
            client = NotebookClient(
                nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": tmp}}
            )
            try:
                client.execute()
            except Exception as exc:  # keep going: the page shows the error, the check fails
                report.problems.append(f"{stem}: execution failed: {type(exc).__name__}")
            report.seconds[stem] = time.perf_counter() - start
            report.problems += _notebook_problems(nb, stem)
            static_outputs(nb)
            body, _ = exporter.from_notebook_node(nb)
            page = out / f"{stem}.html"
            page.write_text(body, encoding="utf-8")
            report.pages.append(page)
            entries.append((page.name, _title(nb, stem), sections.get(stem, "")))
    errata_nb = nbformat.v4.new_notebook()
    errata_nb.cells.append(nbformat.v4.new_markdown_cell(errata_markdown()))
    body, _ = exporter.from_notebook_node(errata_nb)
    (out / "errata.html").write_text(body, encoding="utf-8")
    (out / "index.html").write_text(_index_page(entries), encoding="utf-8")
    (out / "build-report.json").write_text(
        json.dumps({"seconds": report.seconds, "problems": report.problems}, indent=1)
    )
    report.pages.append(out / "index.html")
    report.pages.append(out / "errata.html")
    return report


_ERROR_MARKERS = (
    re.compile(r'data-mime-type="application/vnd\.jupyter\.stderr"'),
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
    >>> check_site(d, d / "none").problems
    ['missing page: index.html', 'missing page: errata.html']
    """
    src = pathlib.Path(notebooks_dir)
    out = pathlib.Path(out_dir)
    report = SiteReport()
    expected = [f"{p.stem}.html" for p in sorted(src.glob("*.ipynb"))] + [
        "index.html",
        "errata.html",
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
        if name not in ("index.html", "errata.html") and f'href="{name}"' not in index:
            report.problems.append(f"index.html does not link {name}")
    built = out / "build-report.json"
    if built.exists():
        report.problems += json.loads(built.read_text()).get("problems", [])
    return report
