"""The DATCOM data folder and the test rocket, shared by the DATCOM tests (a plain module: conftest names collide)."""

import lzma
import math
from pathlib import Path

from gncsim.vehicle.geometry import FinSet, Nose, RocketGeometry

DATA = Path(__file__).resolve().parents[2] / "data" / "datcom"
ROOT = Path(__file__).resolve().parents[3]

#: Real DATCOM runs of decks gncsim wrote (tests/data/datcom/SOURCES.md): stem -> rocket file
#: (relative to DATA / "rocket", or to the repository root for the shipped Calisto).
CALISTO_RUNS = {
    "calisto": ROOT / "rockets" / "calisto.yaml",
    "calisto_notail": DATA / "rocket" / "calisto_notail.yaml",
    "calisto_notail_r0": DATA / "rocket" / "calisto_notail.yaml",
    "calisto_long_boattail": DATA / "rocket" / "calisto_long_boattail.yaml",
    "calisto_long_boattail_r0": DATA / "rocket" / "calisto_long_boattail.yaml",
}


def make_rocket(count: int = 4) -> RocketGeometry:
    """The rocket of rocket/rocket_4fin_st.inp."""
    fins = FinSet(count=count, root_chord=0.12, tip_chord=0.06, span=0.10,
                  sweep_length=0.10 * math.tan(math.radians(30.0)), thickness=0.006, station=1.38,
                  body_radius=0.05)
    return RocketGeometry(nose=Nose("tangent_ogive", 0.30, 0.05), body_length=1.20, fin_sets=(fins,))


def real_output_text(stem: str) -> str:
    """The text of a real DATCOM output in rocket/ (stored xz-compressed when large)."""
    plain = DATA / "rocket" / f"{stem}.out"
    if plain.is_file():
        return plain.read_text()
    with lzma.open(DATA / "rocket" / f"{stem}.out.xz", "rt") as fh:
        return fh.read()
