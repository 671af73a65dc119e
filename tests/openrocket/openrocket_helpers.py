"""Paths of the real .ork files and builders of their variants (ZIP, gzip, broken)."""

from __future__ import annotations

import gzip
import io
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "openrocket"
BELLA = DATA / "EPFL--BellaLui--2020" / "rocket.ork"
ELLIPTICAL = DATA / "rocket_with_elliptical_fins" / "rocket.ork"
DESIGNS = {"bella_lui": BELLA, "elliptical": ELLIPTICAL}
K828FJ = ROOT / "rockets" / "data" / "AeroTech_K828FJ.eng"


def as_zip(xml: bytes, member: str = "rocket.ork") -> bytes:
    """The XML as OpenRocket's ZIP container."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr(member, xml)
    return buf.getvalue()


def as_gzip(xml: bytes) -> bytes:
    """The XML gzip-compressed, as the oldest OpenRocket versions wrote it."""
    return gzip.compress(xml)


def replace_once(text: str, old: str, new: str) -> str:
    """``text`` with the first ``old`` replaced (which must be there)."""
    assert old in text, old
    return text.replace(old, new, 1)


def xml_components(path: Path) -> list[ET.Element]:
    """Every component element of the first stage, depth first, read with the plain ElementTree."""
    root = ET.parse(path).getroot()
    stage = root.find("rocket/subcomponents/stage")
    out = []

    def walk(el):
        for c in el.findall("subcomponents/*"):
            out.append(c)
            walk(c)

    walk(stage)
    return out
