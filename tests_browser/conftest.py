import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))

from labdriver import LabServer, chromium  # noqa: E402

BUILD = pathlib.Path(__file__).resolve().parents[1] / "build" / "browser"


@pytest.fixture(scope="session")
def lab():
    with LabServer() as server:
        yield server


@pytest.fixture(scope="session")
def browser():
    with chromium() as b:
        yield b


@pytest.fixture(scope="session")
def screenshots():
    BUILD.mkdir(parents=True, exist_ok=True)
    return BUILD
