"""Ask a running Jupyter kernel questions, the way the notebook tests do.

The notebooks show; the tests verify. ``make test`` runs every notebook with nbval (one item
per cell, in one kernel); the plugin :mod:`nbval_course` then hands that kernel, as Run All
left it, to the notebook's test module as a :class:`KernelSession` (fixture ``nbk``), which
asks or drives what the notebook built (``nbk.value("panel.values")``,
``nbk.run("panel.set(k1=0.5)")``) without an assert cell in front of the student.

:class:`KernelNotebook` runs a notebook in a kernel of its own, for what is not a course
notebook under nbval: the small notebooks ``test_student_view.py`` writes, and the
benchmarks. Both send code through :meth:`KernelSession.run`: one way to run a cell.
"""

from __future__ import annotations

import ast
import json
import pathlib
import re

import nbformat
from jupyter_client.manager import start_new_kernel

ROOT = pathlib.Path(__file__).resolve().parents[2]
ANSI = re.compile(r"\x1b\[[0-9;]*m")
#: iopub messages that are outputs of a cell (the others: status, comms, execute_input)
OUTPUT_TYPES = ("stream", "display_data", "execute_result", "error")


class CellError(AssertionError):
    """A cell raised, or wrote to stderr."""


def problem(outputs, may_raise: bool = False) -> str | None:
    """What is wrong with a cell's ``outputs``: "raised: ..." or "wrote to stderr: ...", or None.

    ``may_raise``: the cell is meant to raise (tag ``raises-exception``), so an error is fine.
    """
    for out in outputs:
        if out["output_type"] == "error" and not may_raise:
            return "raised:\n" + ANSI.sub("", "\n".join(out["traceback"]))
        if out["output_type"] == "stream" and out["name"] == "stderr":
            return "wrote to stderr:\n" + out["text"][:4000]
    return None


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


class KernelSession:
    """A running kernel (a jupyter_client ``BlockingKernelClient``) and the notebook it ran.

    Parameters
    ----------
    client
        The kernel's client: nbval's (``IPyNbFile.kernel.kc``) or one of
        :class:`KernelNotebook`'s.
    nb
        The notebook, with the outputs of its cells after Run All.
    name
        What error messages call it (the notebook's file name).
    timeout
        Seconds one piece of code may take before :meth:`run` gives up.
    """

    def __init__(self, client, nb, name: str, timeout: float = 300.0):
        self.client = client
        self.nb = nb
        self.name = name
        self.timeout = timeout

    def execute(self, code: str) -> list:
        """Run ``code`` and return its outputs (nbformat nodes), errors included."""
        outputs: list = []

        def keep(msg):
            if msg["header"]["msg_type"] in OUTPUT_TYPES:
                outputs.append(nbformat.v4.output_from_msg(msg))
            elif msg["header"]["msg_type"] == "clear_output":
                outputs.clear()  # as a front end does (wait=True only delays the same)

        try:
            self.client.execute_interactive(
                code,
                store_history=False,
                allow_stdin=False,
                stop_on_error=False,
                timeout=self.timeout,
                output_hook=keep,
            )
        except TimeoutError:
            raise CellError(
                f"{self.name}: code still running after {self.timeout:g} s:\n{code}"
            ) from None
        return outputs

    def run(self, code: str) -> list:
        """Run ``code`` in the kernel; its outputs, or :class:`CellError` on an error or stderr."""
        outputs = self.execute(code)
        wrong = problem(outputs)
        if wrong:
            raise CellError(f"{self.name}: test code {wrong}")
        return outputs

    def value(self, expr: str):
        """The value of ``expr`` in the kernel, through JSON (``repr`` for the rest)."""
        outs = self.run(f"__import__('json').dumps({expr}, default=repr)")
        for out in outs:
            if out.get("output_type") == "execute_result":
                return json.loads(ast.literal_eval(out["data"]["text/plain"]))
        raise CellError(f"{self.name}: no value for {expr!r}")

    def cells(self, kind: str = "code") -> list[tuple[int, str]]:
        """``(index, source)`` of every cell of ``kind``."""
        return [(i, c.source) for i, c in enumerate(self.nb.cells) if c.cell_type == kind]

    def outputs_text(self, index: int) -> str:
        """Everything cell ``index`` showed after Run All, as text."""
        return outputs_text(self.nb, index)


class KernelNotebook(KernelSession):
    """A notebook run top to bottom in a kernel of its own, kept for questions.

    :meth:`start` runs every code cell in order, as Run All does, and fails on the first
    cell that raises (unless tagged ``raises-exception``) or writes to stderr.
    """

    def __init__(self, path, timeout: float = 300.0):
        self.path = pathlib.Path(path)
        super().__init__(None, nbformat.read(self.path, as_version=4), self.path.name, timeout)
        self._manager = None

    def start(self) -> KernelNotebook:
        self._manager, self.client = start_new_kernel(
            kernel_name="python3", cwd=str(self.path.parent), startup_timeout=60
        )
        for index, cell in enumerate(self.nb.cells):
            if cell.cell_type != "code":
                continue
            cell.outputs = self.execute(cell.source)
            wrong = problem(cell.outputs, "raises-exception" in cell.metadata.get("tags", []))
            if wrong:
                raise CellError(f"{self.name} cell {index} {wrong}")
        return self

    def stop(self) -> None:
        """Stop the kernel at once: every question has been asked (no graceful shutdown)."""
        if self._manager is not None:
            self.client.stop_channels()
            self._manager.shutdown_kernel(now=True)
            self._manager = None


def prompt(nbk, panel: str) -> str:
    """The "Try this" text that panel ``panel`` (a kernel variable) shows."""
    return nbk.value(
        f"next(w.value for w in {panel}.widget.children if 'nlctrl-prompt' in w._dom_classes)"
    )


def assert_answers_not_before(nbk, before: dict) -> None:
    """Fail if a form of an answer appears in a cell above its check (``before``: call -> forms)."""
    order = [c.source for c in nbk.nb.cells]
    for check, forms in before.items():
        at = next(i for i, src in enumerate(order) if check in src)
        earlier = "\n".join(order[:at])
        for form in forms:
            assert form not in earlier, (check, form)
