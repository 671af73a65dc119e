"""numba's on-disk cache of the plant is keyed on every compiled source, not only the entry point's file."""

from __future__ import annotations

import pytest

from gncsim.dynamics import cache
from gncsim.dynamics import kernel as K
from gncsim.flight import truth


def _locator(dispatcher):
    return dispatcher._cache._impl.locator


def test_the_entry_points_cache_is_stamped_with_the_digest_of_all_compiled_sources():
    for fn in (K.advance, K.derivatives, truth._truth_batch):
        loc = _locator(fn)
        assert type(loc).__name__ == "SourcesDigestLocator"
        assert loc.get_source_stamp() == cache.sources_digest()
        # numba's own choice of directory is kept
        assert loc.get_cache_path()


def test_editing_any_compiled_source_changes_the_stamp(two_compiled_sources):
    files = two_compiled_sources
    before = cache.sources_digest()
    assert cache.sources_digest() == before  # stable while nothing changes
    files[1].write_text("# forces.py, edited\n")
    assert cache.sources_digest() != before  # an edit of a module the entry point inlines


def test_the_sources_cover_the_dynamics_package_and_the_truth():
    names = {p.name for p in cache.COMPILED_SOURCES}
    assert {"kernel.py", "forces.py", "motion.py", "interpolation.py", "truth.py"} <= names
    assert all(p.is_file() for p in cache.COMPILED_SOURCES)


def _compiled_modules_outside_the_digest():
    from pathlib import Path

    from gncsim.dynamics.cache import COMPILED_SOURCES

    root = Path(__file__).resolve().parents[2] / "gncsim"
    ours = {p.resolve() for p in COMPILED_SOURCES}
    return sorted(p for p in root.rglob("*.py") if p.resolve() not in ours and "njit" in p.read_text())


@pytest.mark.parametrize("path", _compiled_modules_outside_the_digest(), ids=lambda p: p.name)
def test_a_compiled_function_outside_the_digest_calls_only_its_own_module(path):
    """numba keys the cache of these modules on their own file: a compiled function there must not inline
    anything imported from another gncsim module, or an edit of that module would leave the cache stale
    (put such a module's sources into gncsim.dynamics.cache.COMPILED_SOURCES instead)."""
    import ast

    tree = ast.parse(path.read_text())
    imported = {a.asname or a.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.level > 0
                for a in node.names}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and any("njit" in ast.unparse(d) for d in node.decorator_list):
            names = {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
            assert not names & imported, f"{path.name}: {node.name} uses {sorted(names & imported)} from another module"
