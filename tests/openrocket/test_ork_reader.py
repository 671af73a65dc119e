"""Safe reading of .ork files: containers, versions and every kind of hostile or broken input."""

from __future__ import annotations

import io
import zipfile

import pytest

from gncsim.errors import GncsimInputError
from gncsim.openrocket import reader
from gncsim.openrocket.reader import parse_ork_bytes, read_ork

from openrocket_helpers import BELLA, ELLIPTICAL, as_gzip, as_zip

MINIMAL = b"<?xml version='1.0'?><openrocket version='1.9' creator='t'><rocket/></openrocket>"


def _tags(root):
    return [(e.tag, (e.text or "").strip(), sorted(e.attrib.items())) for e in root.iter()]


@pytest.mark.parametrize("path", [BELLA, ELLIPTICAL], ids=["1.4", "1.9"])
@pytest.mark.parametrize("wrap", [as_zip, as_gzip], ids=["zip", "gzip"])
def test_containers_give_the_same_tree(path, wrap):
    plain = read_ork(path)
    wrapped = parse_ork_bytes(wrap(path.read_bytes()), path)
    assert plain.container == "xml" and wrapped.container in ("zip", "gzip")
    assert _tags(plain.root) == _tags(wrapped.root)
    assert wrapped.version == plain.version


def test_versions_and_creators_of_the_real_files():
    assert (read_ork(BELLA).version, read_ork(BELLA).creator) == ("1.4", "OpenRocket 15.03")
    assert (read_ork(ELLIPTICAL).version, read_ork(ELLIPTICAL).creator) == ("1.9", "OpenRocket 23.09")


def test_elements_know_their_line():
    doc = read_ork(ELLIPTICAL)
    fins = doc.root.find(".//ellipticalfinset")
    assert fins.line == 141  # <ellipticalfinset> opens on line 141 of the file


@pytest.mark.parametrize("version", ["1.11", "1.99", "2.0"])
def test_newer_version_is_read_with_a_warning(version):
    doc = parse_ork_bytes(MINIMAL.replace(b"'1.9'", f"'{version}'".encode()))
    assert doc.version == version
    assert any("newer" in w for w in doc.warnings)


BOMBS = {
    "billion laughs": b"""<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>
<openrocket version="1.9"><rocket><name>&lol3;</name></rocket></openrocket>""",
    "external entity": b"""<?xml version="1.0"?>
<!DOCTYPE r [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<openrocket version="1.9"><rocket><name>&xxe;</name></rocket></openrocket>""",
    "parameter entity": b"""<?xml version="1.0"?>
<!DOCTYPE r [<!ENTITY % p SYSTEM "http://example.invalid/x.dtd"> %p;]>
<openrocket version="1.9"/>""",
    "external DTD": b"""<?xml version="1.0"?>
<!DOCTYPE openrocket SYSTEM "http://example.invalid/or.dtd"><openrocket version="1.9"/>""",
}


@pytest.mark.parametrize("name", list(BOMBS))
@pytest.mark.parametrize("wrap", [lambda b: b, as_zip], ids=["xml", "zip"])
def test_xml_bombs_are_refused_before_any_expansion(name, wrap):
    with pytest.raises(GncsimInputError, match="refused"):
        parse_ork_bytes(wrap(BOMBS[name]), "bomb.ork")


NOT_ORK = {
    "empty": b"",
    "binary": bytes(range(256)) * 4,
    "text": b"just some text\n",
    "json": b'{"rocket": 1}',
    "broken xml": b"<openrocket version='1.9'><rocket></openrocket>",
    "other root": b"<svg version='1.1'/>",
    "broken zip": b"PK\x03\x04" + b"\x00" * 64,
    "broken gzip": b"\x1f\x8b" + b"\x00" * 32,
    "zip without document": as_zip(b"", member="folder/"),
}


@pytest.mark.parametrize("name", list(NOT_ORK))
def test_not_an_ork_file_is_one_clear_error(name):
    with pytest.raises(GncsimInputError) as exc:
        parse_ork_bytes(NOT_ORK[name], "x.ork")
    assert "\n" not in exc.value.format()


@pytest.mark.parametrize("version", ["", "abc", "0.9", "1", "1.x", "1.4.2"])
def test_unknown_document_version_is_refused(version):
    with pytest.raises(GncsimInputError, match="version"):
        parse_ork_bytes(MINIMAL.replace(b"version='1.9'", f"version='{version}'".encode()))


def _zip_bomb(size: int) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        with z.open("rocket.ork", "w", force_zip64=True) as member:
            member.write(MINIMAL[:-len(b"</openrocket>")])
            chunk = b" " * (1 << 20)
            for _ in range(size >> 20):
                member.write(chunk)
            member.write(b"</openrocket>")
    return buf.getvalue()


def test_zip_bomb_by_declared_size(monkeypatch):
    monkeypatch.setattr(reader, "MAX_XML_BYTES", 4 << 20)
    data = _zip_bomb(8 << 20)
    assert len(data) < 100_000
    with pytest.raises(GncsimInputError, match="ZIP bomb"):
        parse_ork_bytes(data, "bomb.ork")


def test_zip_bomb_by_compression_ratio():
    data = _zip_bomb(2 << 20)  # 2 MB of blanks in a few kB: far beyond any real design's ratio
    with pytest.raises(GncsimInputError, match="compression ratio"):
        parse_ork_bytes(data, "bomb.ork")


def test_zip_member_that_lies_about_its_size(monkeypatch):
    """A member whose headers declare less than it holds is never read beyond the declared size; the CRC fails."""
    monkeypatch.setattr(reader, "MAX_COMPRESSION_RATIO", 1e9)
    data = bytearray(as_zip(MINIMAL[:-13] + b" " * 200_000 + b"</openrocket>"))
    declared = (1000).to_bytes(4, "little")
    data[22:26] = declared                      # local file header: uncompressed size
    cd = data.rfind(b"PK\x01\x02")
    data[cd + 24: cd + 28] = declared           # central directory: uncompressed size
    with pytest.raises(GncsimInputError, match="cannot read ZIP member 'rocket.ork'"):
        parse_ork_bytes(bytes(data), "liar.ork")


def test_gzip_bomb(monkeypatch):
    monkeypatch.setattr(reader, "MAX_XML_BYTES", 1 << 20)
    with pytest.raises(GncsimInputError, match="bomb"):
        parse_ork_bytes(as_gzip(MINIMAL[:-13] + b" " * (3 << 20) + b"</openrocket>"), "bomb.ork")


def test_oversized_file_is_refused(monkeypatch, tmp_path):
    monkeypatch.setattr(reader, "MAX_FILE_BYTES", 1000)
    p = tmp_path / "big.ork"
    p.write_bytes(MINIMAL + b" " * 2000)
    with pytest.raises(GncsimInputError, match="larger"):
        read_ork(p)


def test_missing_file(tmp_path):
    with pytest.raises(GncsimInputError, match="not found"):
        read_ork(tmp_path / "none.ork")
