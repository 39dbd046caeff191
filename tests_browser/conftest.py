import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))

from labdriver import LabServer, launch_browser  # noqa: E402

BUILD = pathlib.Path(__file__).resolve().parents[1] / "build" / "browser"


@pytest.fixture(scope="session")
def lab():
    with LabServer() as server:
        yield server


@pytest.fixture(scope="session")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = launch_browser(p)
        yield b
        b.close()


@pytest.fixture(scope="session")
def screenshots():
    BUILD.mkdir(parents=True, exist_ok=True)
    return BUILD
