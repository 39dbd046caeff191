import pathlib

import nlctrl_helpers
from nlctrl_helpers.tools.api import SECTIONS, api_markdown

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_api_page_is_current():
    text = (ROOT / "api.md").read_text(encoding="utf-8")
    assert text == api_markdown(), "run: python -m nlctrl_helpers api > api.md"


def test_every_public_name_listed_once_and_resolves():
    listed = [n for _, names in SECTIONS for n in names]
    assert sorted(listed) == sorted(nlctrl_helpers._PUBLIC)
    page = api_markdown()
    for name in listed:
        assert f"| `{name}(" in page
        assert callable(getattr(nlctrl_helpers, name))
    assert "region of attraction" in page.lower() or "region_of_attraction" in page
