"""Safe reading of OpenRocket design files (.ork).

An .ork file is plain XML, a ZIP archive holding that XML (OpenRocket's
default since 12.x) or, from the oldest versions, gzip-compressed XML. The
reader refuses anything that could make it expand or fetch data: document
type and entity declarations are refused outright (so there is no entity
expansion and no external entity), the file and its uncompressed XML are
capped in size, and a ZIP member is checked against its declared size, its
compression ratio and its actual size while it is read.
"""

from __future__ import annotations

import gzip
import io
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from ..errors import GncsimInputError

__all__ = [
    "MAX_FILE_BYTES", "MAX_XML_BYTES", "MAX_COMPRESSION_RATIO", "SUPPORTED_VERSIONS",
    "OrkElement", "OrkDocument", "read_ork", "parse_ork_bytes",
]

#: Largest .ork file accepted, bytes.
MAX_FILE_BYTES = 32 * 1024 * 1024
#: Largest uncompressed XML accepted, bytes (a large stored simulation is a few MB).
MAX_XML_BYTES = 64 * 1024 * 1024
#: Largest ratio of uncompressed to compressed size accepted for a ZIP or gzip member.
MAX_COMPRESSION_RATIO = 200.0
#: OpenRocket document versions this reader knows (newer ones are read with a warning).
SUPPORTED_VERSIONS = ("1.0", "1.1", "1.2", "1.3", "1.4", "1.5", "1.6", "1.7", "1.8", "1.9", "1.10")

_CHUNK = 1 << 16


class OrkElement(ET.Element):
    """An XML element that remembers the line it starts on (``line``)."""

    line: int = 0


@dataclass
class OrkDocument:
    """A parsed .ork file.

    Attributes
    ----------
    root : OrkElement
        The ``<openrocket>`` element.
    version : str
        The document version (``version`` attribute).
    creator : str
        The program that wrote it.
    path : Path
        The file it was read from.
    container : str
        ``'xml'``, ``'zip'`` or ``'gzip'``.
    warnings : list of str
        Things the user should know (a newer document version).
    """

    root: OrkElement
    version: str
    creator: str
    path: Path
    container: str
    warnings: list[str] = field(default_factory=list)

    def error(self, message: str, element: ET.Element | None = None, field: str | None = None) -> GncsimInputError:
        """A :class:`GncsimInputError` located at ``element``'s line."""
        return GncsimInputError(message, file=self.path, line=getattr(element, "line", None) or None, field=field)


def _read_capped(stream, limit: int, path: Path, what: str) -> bytes:
    out = io.BytesIO()
    while True:
        chunk = stream.read(_CHUNK)
        if not chunk:
            return out.getvalue()
        out.write(chunk)
        if out.tell() > limit:
            raise GncsimInputError(f"{what} expands beyond {limit // (1024 * 1024)} MB: refused as a compression bomb",
                                   file=path)


def _unzip(data: bytes, path: Path) -> bytes:
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
        infos = [i for i in archive.infolist() if not i.is_dir()]
    except (zipfile.BadZipFile, ValueError, NotImplementedError) as exc:
        raise GncsimInputError(f"not a readable ZIP archive ({exc})", file=path) from None
    candidates = [i for i in infos if i.filename.lower().endswith((".ork", ".xml", ".rkt"))] or infos
    if not candidates:
        raise GncsimInputError("the ZIP archive holds no OpenRocket document", file=path)
    total_declared = sum(i.file_size for i in infos)
    if total_declared > MAX_XML_BYTES + MAX_FILE_BYTES:
        raise GncsimInputError(f"the ZIP archive declares {total_declared} bytes uncompressed: refused as a ZIP bomb",
                               file=path)
    info = candidates[0]
    if info.file_size > MAX_XML_BYTES:
        raise GncsimInputError(f"ZIP member {info.filename!r} declares {info.file_size} bytes uncompressed: "
                               f"refused as a ZIP bomb", file=path)
    if info.compress_size > 0 and info.file_size / info.compress_size > MAX_COMPRESSION_RATIO:
        raise GncsimInputError(f"ZIP member {info.filename!r} has a compression ratio of "
                               f"{info.file_size / info.compress_size:.0f}: refused as a ZIP bomb", file=path)
    try:
        with archive.open(info) as member:
            body = _read_capped(member, MAX_XML_BYTES, path, f"ZIP member {info.filename!r}")
    except (zipfile.BadZipFile, NotImplementedError, RuntimeError, EOFError, OSError) as exc:
        raise GncsimInputError(f"cannot read ZIP member {info.filename!r} ({exc})", file=path) from None
    if len(body) > max(info.compress_size, 1) * MAX_COMPRESSION_RATIO:
        raise GncsimInputError(f"ZIP member {info.filename!r} expands {len(body)} bytes from {info.compress_size}: "
                               f"refused as a ZIP bomb", file=path)
    return body


def _gunzip(data: bytes, path: Path) -> bytes:
    try:
        with gzip.GzipFile(fileobj=io.BytesIO(data)) as g:
            body = _read_capped(g, MAX_XML_BYTES, path, "the gzip stream")
    except (OSError, EOFError) as exc:
        raise GncsimInputError(f"not a readable gzip stream ({exc})", file=path) from None
    if len(body) > len(data) * MAX_COMPRESSION_RATIO:
        raise GncsimInputError(f"the gzip stream expands {len(body)} bytes from {len(data)}: refused as a compression "
                               f"bomb", file=path)
    return body


def _parse_xml(body: bytes, path: Path) -> OrkElement:
    """Parse with expat, refusing DOCTYPE and ENTITY declarations and external references."""
    builder = ET.TreeBuilder(element_factory=OrkElement)
    parser = expat.ParserCreate()

    def refuse(what):
        def handler(*_args):
            raise GncsimInputError(f"the XML holds {what}: refused (no entity expansion, no external entities)",
                                   file=path, line=parser.CurrentLineNumber)
        return handler

    def start(tag, attrs):
        el = builder.start(tag, attrs)
        el.line = parser.CurrentLineNumber

    parser.StartDoctypeDeclHandler = refuse("a DOCTYPE declaration")
    parser.EntityDeclHandler = refuse("an ENTITY declaration")
    parser.UnparsedEntityDeclHandler = refuse("an unparsed ENTITY declaration")
    parser.ExternalEntityRefHandler = refuse("an external entity reference")
    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    parser.buffer_text = True
    try:
        parser.Parse(body, True)
    except expat.ExpatError as exc:
        raise GncsimInputError(f"not well-formed XML: {expat.ErrorString(exc.code)}", file=path,
                               line=exc.lineno) from None
    return builder.close()


def parse_ork_bytes(data: bytes, path: str | Path = "<ork>") -> OrkDocument:
    """Parse the bytes of an .ork file (plain XML, ZIP or gzip).

    Raises
    ------
    GncsimInputError
        Not XML, ZIP or gzip; a DOCTYPE or ENTITY declaration; a compression
        bomb; a root element other than ``<openrocket>``; no version.
    """
    path = Path(path)
    if len(data) > MAX_FILE_BYTES:
        raise GncsimInputError(f"file is larger than {MAX_FILE_BYTES // (1024 * 1024)} MB", file=path)
    if data[:4] == b"PK\x03\x04":
        container, body = "zip", _unzip(data, path)
    elif data[:2] == b"\x1f\x8b":
        container, body = "gzip", _gunzip(data, path)
    else:
        container, body = "xml", data
    if len(body) > MAX_XML_BYTES:
        raise GncsimInputError(f"XML is larger than {MAX_XML_BYTES // (1024 * 1024)} MB", file=path)
    head = body[:64].lstrip(b"\xef\xbb\xbf \t\r\n")
    if not head.startswith(b"<"):
        raise GncsimInputError("not an OpenRocket file: neither XML nor a ZIP archive", file=path)
    root = _parse_xml(body, path)
    if root.tag != "openrocket":
        raise GncsimInputError(f"not an OpenRocket document: the root element is <{root.tag}>, not <openrocket>",
                               file=path, line=root.line)
    version = root.get("version")
    if not version:
        raise GncsimInputError("the <openrocket> element has no document version", file=path, line=root.line)
    doc = OrkDocument(root, version, root.get("creator", ""), path, container)
    try:
        parts = tuple(int(p) for p in version.split("."))
    except ValueError:
        raise GncsimInputError(f"unknown document version {version!r}", file=path, line=root.line) from None
    if len(parts) != 2 or parts < (1, 0):
        raise GncsimInputError(f"unknown document version {version!r} (this reader knows 1.0 to "
                               f"{SUPPORTED_VERSIONS[-1]})", file=path, line=root.line)
    if version not in SUPPORTED_VERSIONS:
        doc.warnings.append(f"document version {version} is newer than {SUPPORTED_VERSIONS[-1]}, the newest this "
                            f"reader knows; it was read as far as it goes")
    return doc


def read_ork(path: str | Path) -> OrkDocument:
    """Read and parse an .ork file safely (see :func:`parse_ork_bytes`)."""
    path = Path(path)
    if not path.is_file():
        raise GncsimInputError("OpenRocket file not found", file=path)
    if path.stat().st_size > MAX_FILE_BYTES:
        raise GncsimInputError(f"file is larger than {MAX_FILE_BYTES // (1024 * 1024)} MB", file=path)
    return parse_ork_bytes(path.read_bytes(), path)
