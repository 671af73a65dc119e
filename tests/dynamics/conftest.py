"""Fixtures of the compiled-plant tests."""

from __future__ import annotations

import pytest

from gncsim.dynamics import cache


@pytest.fixture
def two_compiled_sources(tmp_path, monkeypatch):
    """Two stand-in sources (``kernel.py``, ``forces.py``) as the whole of the plant's compiled sources."""
    files = []
    for name in ("kernel.py", "forces.py"):
        p = tmp_path / name
        p.write_text(f"# {name}\n")
        files.append(p)
    monkeypatch.setattr(cache, "COMPILED_SOURCES", tuple(files))
    return files
