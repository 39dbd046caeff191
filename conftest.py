"""Repository-wide pytest hooks.

Notebook cells run by nbval must not write to stderr: that is where Python warnings
(and tracebacks printed by callbacks) go, and the course promises notebooks that run
without warnings. nbval's lax mode does not compare outputs, so this hook checks them.
"""

import pytest


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    result = yield
    outputs = getattr(item, "test_outputs", None) or []
    for out in outputs:
        if out.get("output_type") == "stream" and out.get("name") == "stderr":
            text = out.get("text", "")
            raise AssertionError(f"{item.nodeid} wrote to stderr (a warning?):\n{text[:2000]}")
    return result
