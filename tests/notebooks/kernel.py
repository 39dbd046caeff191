"""Run a course notebook in a real kernel, then ask the kernel questions.

The notebooks show; these tests verify. :class:`KernelNotebook` executes every cell of a
notebook in order with nbclient (as *Run All* does), fails on an error or on any
stderr output (a warning), and keeps the kernel alive so that a test can then inspect
or drive what the notebook built (``nbk.value("panel.values")``, ``nbk.run("...")``)
without a single assert cell in front of the student.
"""

from __future__ import annotations

import ast
import copy
import json
import pathlib

import nbformat
from nbclient import NotebookClient

ROOT = pathlib.Path(__file__).resolve().parents[2]


#: Notebooks as they were right after Run All, by resolved path, in this process (one
#: pytest worker): a notebook's own test module records its run here, so that other
#: tests needing only the outputs (test_answers_hidden.py) do not execute it again.
_RUN_ALL: dict[pathlib.Path, nbformat.NotebookNode] = {}


def after_run_all(path) -> nbformat.NotebookNode:
    """The notebook at ``path`` with its outputs after Run All (a copy: do not mutate it).

    Executed here only when no test in this process ran it yet. Conftest puts every test of
    one notebook (its module and the other files' tests of it) on the same worker.
    """
    path = pathlib.Path(path).resolve()
    if path not in _RUN_ALL:
        nbk = KernelNotebook(path)
        try:
            nbk.start()
        finally:
            nbk.stop()
    return _RUN_ALL[path]


def outputs_text(nb, index: int) -> str:
    """Everything cell ``index`` of ``nb`` showed, as text (streams, plain, markdown, html)."""
    parts = []
    for out in nb.cells[index].get("outputs", []):
        if "text" in out:
            parts.append(out["text"])
        for mime in ("text/plain", "text/markdown", "text/html"):
            if mime in out.get("data", {}):
                parts.append(out["data"][mime])
    return "\n".join(parts)


class CellError(AssertionError):
    """A cell raised, or wrote to stderr."""


class KernelNotebook:
    """A notebook executed top to bottom, with its kernel kept for questions."""

    def __init__(self, path, timeout: float = 300.0):
        self.path = pathlib.Path(path)
        self.nb = nbformat.read(self.path, as_version=4)
        self.client = NotebookClient(
            self.nb,
            timeout=timeout,
            kernel_name="python3",
            resources={"metadata": {"path": str(self.path.parent)}},
            # every test has asked its questions when the kernel stops: kill it rather than
            # wait (about 0.5 s per kernel) for a graceful shutdown nobody looks at
            shutdown_kernel="immediate",
        )
        self._extra = 0

    # -- lifecycle ---------------------------------------------------------------------
    def start(self) -> KernelNotebook:
        self.client.km = self.client.create_kernel_manager()
        self.client.start_new_kernel()
        self.client.start_new_kernel_client()
        for index, cell in enumerate(self.nb.cells):
            if cell.cell_type != "code":
                continue
            try:
                self.client.execute_cell(cell, index)
            except Exception as exc:  # CellExecutionError carries the traceback text
                raise CellError(f"{self.path.name} cell {index} raised:\n{exc}") from None
            for out in cell.outputs:
                if out.get("output_type") == "stream" and out.get("name") == "stderr":
                    raise CellError(
                        f"{self.path.name} cell {index} wrote to stderr:\n{out['text'][:2000]}"
                    )
        _RUN_ALL[self.path.resolve()] = copy.deepcopy(self.nb)
        return self

    def stop(self) -> None:
        if getattr(self.client, "km", None) is not None:
            self.client._cleanup_kernel()

    # -- questions -----------------------------------------------------------------------
    def run(self, code: str) -> list:
        """Execute ``code`` in the kernel (not in the notebook) and return its outputs."""
        cell = nbformat.v4.new_code_cell(code)
        self._extra += 1
        # nbclient stores the executed cell at its index: lend it a slot past the notebook's
        self.nb.cells.append(cell)
        try:
            self.client.execute_cell(cell, len(self.nb.cells) - 1)
        except Exception as exc:
            raise CellError(f"{self.path.name}: test code raised:\n{exc}") from None
        finally:
            self.nb.cells.pop()
        errors = [o for o in cell.outputs if o.get("name") == "stderr"]
        if errors:
            raise CellError(f"{self.path.name}: test code wrote to stderr:\n{errors[0]['text']}")
        return cell.outputs

    def value(self, expr: str):
        """The value of ``expr`` in the kernel, through JSON (``repr`` for the rest)."""
        outs = self.run(f"__import__('json').dumps({expr}, default=repr)")
        for out in outs:
            if out.get("output_type") == "execute_result":
                return json.loads(ast.literal_eval(out["data"]["text/plain"]))
        raise CellError(f"{self.path.name}: no value for {expr!r}")

    def cells(self, kind: str = "code") -> list[tuple[int, str]]:
        """``(index, source)`` of every cell of ``kind``."""
        return [(i, c.source) for i, c in enumerate(self.nb.cells) if c.cell_type == kind]

    def outputs_text(self, index: int) -> str:
        """Everything cell ``index`` showed, as text (streams, plain and markdown/html data)."""
        return outputs_text(self.nb, index)
