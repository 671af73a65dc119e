"""numba's on-disk cache of the plant is keyed on every compiled source, not only the entry point's file."""

from __future__ import annotations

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


def test_editing_any_compiled_source_changes_the_stamp(tmp_path, monkeypatch):
    files = []
    for name in ("kernel.py", "forces.py"):
        p = tmp_path / name
        p.write_text(f"# {name}\n")
        files.append(p)
    monkeypatch.setattr(cache, "COMPILED_SOURCES", tuple(files))
    before = cache.sources_digest()
    assert cache.sources_digest() == before  # stable while nothing changes
    files[1].write_text("# forces.py, edited\n")
    assert cache.sources_digest() != before  # an edit of a module the entry point inlines


def test_the_sources_cover_the_dynamics_package_and_the_truth():
    names = {p.name for p in cache.COMPILED_SOURCES}
    assert {"kernel.py", "forces.py", "motion.py", "interpolation.py", "truth.py"} <= names
    assert all(p.is_file() for p in cache.COMPILED_SOURCES)
