import json
import pathlib
import subprocess
import sys

import pytest

from nlctrl_helpers.tools.mycopy import MANIFEST, make_personal_copy


def nb(text):
    return json.dumps({"cells": [{"cell_type": "markdown", "source": text}], "nbformat": 4})


def test_update_never_overwrites_an_edited_copy(tmp_path):
    course, work = tmp_path / "notebooks", tmp_path / "my-work"
    course.mkdir()
    (course / "01_a.ipynb").write_text(nb("course v1"))
    (course / "02_b.ipynb").write_text(nb("course v1"))
    first = make_personal_copy(course, work)
    assert first.copied == ["01_a.ipynb", "02_b.ipynb"]
    # the student edits a copy, then the course is updated and gains a notebook
    (work / "01_a.ipynb").write_text(nb("my answers"))
    (course / "01_a.ipynb").write_text(nb("course v2"))
    (course / "03_c.ipynb").write_text(nb("new"))
    second = make_personal_copy(course, work)
    assert (work / "01_a.ipynb").read_text() == nb("my answers")
    assert (work / "01_a.course-update.ipynb").read_text() == nb("course v2")
    assert second.copied == ["03_c.ipynb"]
    assert second.updates == ["01_a.ipynb"]
    assert "untouched" in second.summary("my-work")
    # unchanged course: nothing new
    third = make_personal_copy(course, work)
    assert third.copied == [] and third.updates == []
    assert json.loads((work / MANIFEST).read_text()).keys() == {
        "01_a.ipynb",
        "02_b.ipynb",
        "03_c.ipynb",
    }


def test_bad_folders_are_rejected(tmp_path):
    with pytest.raises(ValueError, match="course_dir must be an existing folder"):
        make_personal_copy(tmp_path / "nope", tmp_path / "w")
    with pytest.raises(ValueError, match="dest_dir must differ"):
        make_personal_copy(tmp_path, tmp_path)


def test_command_line(tmp_path):
    course = tmp_path / "nb"
    course.mkdir()
    (course / "x.ipynb").write_text(nb("x"))
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "nlctrl_helpers",
            "my-copy",
            "--course",
            str(course),
            "--dest",
            str(tmp_path / "w"),
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert "Copied 1 notebook(s)" in out
    assert pathlib.Path(tmp_path / "w" / "x.ipynb").exists()


def test_my_work_is_git_ignored():
    root = pathlib.Path(__file__).resolve().parents[2]
    assert "my-work/" in (root / ".gitignore").read_text().split()
