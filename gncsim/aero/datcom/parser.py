"""Reader for Digital DATCOM printed output (for006 / ``datcom.out``).

:func:`parse_output` reads the whole file into a :class:`DatcomOutput`: one
:class:`DatcomCase` per case, each holding its static tables
("CHARACTERISTICS AT ANGLE OF ATTACK AND IN SIDESLIP", one per configuration,
Mach number and altitude), its dynamic-derivative tables (``DAMP``), the
body drag breakdown of the partial-output pages (``PART``), and whether the
case failed and why. The layout rules are those of
``tests/data/datcom/FORMAT.md`` §4 and §7: fixed column slices that include
the Fortran carriage-control column, tables ending at the first row whose
ALPHA field is not a number.

Cells
-----
Every table keeps two parallel arrays: ``values`` (float, NaN where the cell
holds no number) and ``text`` (the cell as printed, stripped). A cell's
:attr:`Table.flags` entry is ``""`` for a number, ``"blank"`` for an empty
field (not computed at this α), or the token as printed: ``"NDM"`` (no DATCOM
method), ``"NA"`` (not applicable), ``"******"`` (format overflow, e.g. XCP at
α = 0), ``"Inf"``/``"NaN"``/``"Infinity"`` (broken input). Inf and NaN are
stored as NaN in ``values`` and make the case fail.

Failures
--------
A case is failed (:attr:`DatcomCase.failure`) when DATCOM printed
``THIS CASE NOT RUN`` (with the offending cards marked in the input echo),
a namelist error (``VARIABLE NAME NOT IN NAMELIST``, ``EXECUTION TERMINATING``),
``THIS CASE ABORTED``, the ``LOOP = 1 AND NALT IS NOT EQUAL TO NMACH``
grid reduction, Inf or NaN in a table, or when the file ends without
``END OF JOB`` (a crash, e.g. a ``$`` past column 80). Error markers in the
echo that did not stop the case, ``ANALYSIS TERMINATED AT ALPHA``, and
other messages are kept as warnings.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gncsim.errors import GncsimInputError

__all__ = [
    "STATIC_COLUMNS",
    "DYNAMIC_COLUMNS",
    "FlightCondition",
    "Table",
    "CaseFailure",
    "DatcomCase",
    "DatcomOutput",
    "parse_output",
]

#: Columns of a static table, in print order.
STATIC_COLUMNS = ("ALPHA", "CD", "CL", "CM", "CN", "CA", "XCP", "CLA", "CMA", "CYB", "CNB", "CLB")
_STATIC_SLICES = ((0, 8), (8, 17), (17, 26), (26, 36), (36, 44), (44, 53), (53, 62), (62, 74), (74, 87),
                  (87, 100), (100, 113), (113, 126))
#: Columns of a dynamic-derivative table, in print order.
DYNAMIC_COLUMNS = ("ALPHA", "CLQ", "CMQ", "CLAD", "CMAD", "CLP", "CYP", "CNP", "CNR", "CLR")
_DYNAMIC_SLICES = ((0, 10), (10, 22), (22, 35), (35, 49), (49, 62), (62, 75), (75, 88), (88, 101),
                   (101, 114), (114, 127))
_CONDITION_FIELDS = (
    ("mach", 1, 8), ("altitude", 8, 19), ("velocity", 19, 30), ("pressure", 30, 42), ("temperature", 42, 55),
    ("reynolds", 55, 69), ("sref", 69, 88), ("cbarr", 88, 99), ("blref", 99, 109), ("xcg", 109, 119),
    ("zcg", 119, 129),
)
_BODY_PROPERTY_NAMES = ("wetted_area", "xcg", "zcg", "base_area", "zero_lift_drag", "base_drag",
                        "friction_drag", "pressure_drag")
_BAD_TOKENS = ("INF", "NAN", "INFINITY", "-INF", "-INFINITY", "+INF")
_ERROR_CODES = {
    "A": "unknown variable name", "B": "missing '=' after a variable name",
    "C": "subscript on a non-array variable", "D": "several values for a non-array variable",
    "E": "more values than the array holds", "F": "syntax error",
}
_FORTRAN_EXP = re.compile(r"^([+-]?\d*\.\d*)([+-]\d{1,3})$")


def _number(text: str) -> float:
    """Parse a printed number; NaN for anything else (tokens, blanks, Inf, NaN)."""
    t = text.strip()
    if not t or t.upper() in _BAD_TOKENS:
        return math.nan
    m = _FORTRAN_EXP.match(t)
    if m:
        t = f"{m.group(1)}E{m.group(2)}"
    try:
        v = float(t)
    except ValueError:
        return math.nan
    return v if math.isfinite(v) else math.nan


def _is_number(text: str) -> bool:
    return not math.isnan(_number(text))


@dataclass(frozen=True)
class FlightCondition:
    """The flight-condition line printed above every table.

    Fields the deck did not give print blank and read as NaN. Units follow
    the ``DIM`` card (``units`` is the length unit, e.g. ``"M"`` or ``"FT"``).
    """

    mach: float
    altitude: float
    velocity: float
    pressure: float
    temperature: float
    reynolds: float
    sref: float
    cbarr: float
    blref: float
    xcg: float
    zcg: float
    units: str = ""

    def as_dict(self) -> dict:
        """JSON-able form (NaN → None)."""
        out = {}
        for name, _, _ in _CONDITION_FIELDS:
            v = getattr(self, name)
            out[name] = None if math.isnan(v) else v
        out["units"] = self.units
        return out


@dataclass
class Table:
    """One printed table (static or dynamic) for one configuration and flight condition.

    Attributes
    ----------
    kind : str
        ``"static"`` or ``"dynamic"``.
    configuration : str
        As printed, e.g. ``"DATCOM BODY ALONE CONFIGURATION"``, ``"WING-BODY CONFIGURATION"``.
    caseid : str
        The case title printed on the page.
    condition : FlightCondition
        Mach, altitude, reference quantities.
    deriv_units : str
        ``"RADIAN"`` or ``"DEGREE"`` (derivative columns).
    columns : tuple of str
        :data:`STATIC_COLUMNS` or :data:`DYNAMIC_COLUMNS`.
    values : ndarray, shape (n_alpha, n_columns)
        Numbers; NaN where the cell holds no number.
    text : list of list of str
        The cells as printed, stripped.
    extra : list of str
        Extra configuration lines (power, ground effect).
    """

    kind: str
    configuration: str
    caseid: str
    condition: FlightCondition
    deriv_units: str
    columns: tuple[str, ...]
    values: np.ndarray
    text: list[list[str]]
    extra: list[str] = field(default_factory=list)

    @property
    def alpha(self) -> np.ndarray:
        """Angles of attack, deg."""
        return self.values[:, 0]

    def column(self, name: str) -> np.ndarray:
        """One column as floats (NaN where no number)."""
        return self.values[:, self.columns.index(name)]

    @property
    def flags(self) -> list[list[str]]:
        """Per cell: ``""`` for a number, ``"blank"``, or the token as printed."""
        return [["" if _is_number(c) else (c or "blank") for c in row] for row in self.text]

    @property
    def mask(self) -> np.ndarray:
        """True where the cell holds a number."""
        return np.isfinite(self.values)

    def has_invalid(self) -> bool:
        """True when a cell prints Inf or NaN (broken input)."""
        return any(c.upper() in _BAD_TOKENS for row in self.text for c in row)

    def is_complete(self, name: str) -> bool:
        """True when column ``name`` has a number at every α."""
        return bool(np.all(np.isfinite(self.column(name))))


@dataclass(frozen=True)
class CaseFailure:
    """Why a case gave no usable result.

    Attributes
    ----------
    case : int
        1-based case number in the file.
    caseid : str
        Case title (from the CASEID card).
    kind : str
        ``"not_run"``, ``"namelist_error"``, ``"aborted"``, ``"grid_reduced"``,
        ``"invalid_values"`` or ``"crashed"``.
    reason : str
        Plain-language explanation.
    card : str or None
        The offending card where DATCOM marked one.
    """

    case: int
    caseid: str
    kind: str
    reason: str
    card: str | None = None

    def message(self) -> str:
        """One-line description."""
        title = f" ({self.caseid})" if self.caseid else ""
        card = f" [card: {self.card.strip()}]" if self.card else ""
        return f"DATCOM case {self.case}{title}: {self.reason}{card}"


@dataclass
class DatcomCase:
    """One DATCOM case: its input cards, tables and status.

    Attributes
    ----------
    index : int
        1-based case number.
    caseid : str
        Case title.
    cards : list of str
        The input cards listed for this case.
    static : list of Table
        Static tables in print order.
    dynamic : list of Table
        Dynamic-derivative tables (``DAMP``).
    body_properties : dict
        ``(altitude, mach)`` → body drag breakdown from the ``PART`` pages
        (``zero_lift_drag``, ``base_drag``, ``friction_drag``, ``pressure_drag``,
        ``wetted_area``, ``base_area``...; NaN for ``NA``).
    failure : CaseFailure or None
        Set when the case failed.
    warnings : list of str
        Messages that did not stop the case.
    cards_listed : bool
        False for a case that appears only in the input echo (DATCOM stopped before it).
    zero_alpha_cn : list of tuple
        ``(configuration, mach, altitude, CN)`` for every table of a symmetric
        configuration (see :func:`symmetric_cards`) that prints a non-zero CN at
        α = 0. A symmetric configuration has CN = 0 there; DATCOM prints
        otherwise when its α grid is too coarse (three angles), and the
        α = 0 slope of that table is then wrong too. Each entry also adds a warning.
    """

    index: int
    caseid: str = ""
    cards: list[str] = field(default_factory=list)
    static: list[Table] = field(default_factory=list)
    dynamic: list[Table] = field(default_factory=list)
    body_properties: dict = field(default_factory=dict)
    failure: CaseFailure | None = None
    warnings: list[str] = field(default_factory=list)
    cards_listed: bool = True
    zero_alpha_cn: list[tuple[str, float, float, float]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when the case ran and its tables are valid."""
        return self.failure is None

    @property
    def configurations(self) -> list[str]:
        """Configuration names of the static tables, in print order, without repeats."""
        return list(dict.fromkeys(t.configuration for t in self.static))


@dataclass
class DatcomOutput:
    """A parsed DATCOM output file.

    Attributes
    ----------
    cases : list of DatcomCase
        All cases, in order.
    end_of_job : bool
        Whether the file ends with ``END OF JOB`` (False after a crash).
    source : str
        File name, or ``"<text>"``.
    """

    cases: list[DatcomCase]
    end_of_job: bool
    source: str = "<text>"

    @property
    def failures(self) -> list[CaseFailure]:
        """The failed cases."""
        return [c.failure for c in self.cases if c.failure is not None]

    @property
    def ok(self) -> bool:
        """True when every case ran and the job ended normally."""
        return self.end_of_job and not self.failures and bool(self.cases)

    def static_tables(self, configuration: str | None = None) -> list[Table]:
        """Static tables of the successful cases, optionally of one configuration
        (matched as a substring of the printed name, case-insensitive)."""
        out = []
        for c in self.cases:
            if c.failure is None:
                for t in c.static:
                    if configuration is None or configuration.upper() in t.configuration.upper():
                        out.append(t)
        return out

    def raise_for_failures(self) -> None:
        """Raise :class:`GncsimInputError` listing every failed case."""
        if not self.cases:
            raise GncsimInputError("no DATCOM case found in the output", file=self.source)
        if self.failures:
            raise GncsimInputError("; ".join(f.message() for f in self.failures), file=self.source)


# ----------------------------------------------------------------------------- parsing
def _strip_cc(line: str) -> str:
    """The card text of an echoed line (without the carriage-control column)."""
    return line[1:81].rstrip()


_CASE_START = "THE FOLLOWING IS A LIST OF ALL INPUT CARDS FOR THIS CASE."


def parse_output(source: str | Path) -> DatcomOutput:
    """Parse DATCOM printed output.

    Parameters
    ----------
    source : str or Path
        The output text, or the path of the file. A string that contains a
        newline is taken as text, otherwise as a path.

    Returns
    -------
    DatcomOutput
        All cases, their tables and failures. Parsing never raises on a failed
        case; call :meth:`DatcomOutput.raise_for_failures` to turn failures into
        an error.

    Raises
    ------
    GncsimInputError
        The file cannot be read or is not DATCOM output.
    """
    name = "<text>"
    if isinstance(source, Path) or ("\n" not in source and len(source) < 4096):
        path = Path(source)
        try:
            text = path.read_text(encoding="ascii", errors="replace")
        except OSError as exc:
            raise GncsimInputError(f"cannot read DATCOM output: {exc.strerror}", file=path) from None
        name = str(path)
    else:
        text = source
    lines = text.replace("\r\n", "\n").split("\n")
    if not _is_datcom_output(lines):
        raise GncsimInputError("this is not Digital DATCOM output (no DATCOM program banner, input-card echo or "
                               "case listing)", file=name)
    end_of_job = any(ln[1:].strip() == "END OF JOB." for ln in lines[-20:])

    echo = _read_echo(lines)
    starts = [i for i, ln in enumerate(lines) if _CASE_START in ln]
    cases: list[DatcomCase] = []
    seen_cards: list[str] = []  # cards of this and every earlier case (SAVE carries them over)
    for k, start in enumerate(starts):
        stop = starts[k + 1] if k + 1 < len(starts) else len(lines)
        seg = lines[start + 1:stop]
        cards, body_at = _case_cards(seg)
        if not cards:
            continue
        case = DatcomCase(index=len(cases) + 1, cards=[c for c, _ in cards])
        for c in case.cards:
            if c.startswith("CASEID"):
                case.caseid = c[6:].strip()
        echo_cards = echo[case.index - 1] if case.index - 1 < len(echo) else []
        _read_results(case, seg, body_at, echo_cards)
        seen_cards += case.cards
        if symmetric_cards(seen_cards):
            _flag_zero_alpha_cn(case)
        cases.append(case)
    # echo cases that never got a listing (the program stopped before them)
    for k in range(len(cases), len(echo)):
        caseid = next((c[6:].strip() for c, _ in echo[k] if c.startswith("CASEID")), "")
        case = DatcomCase(index=k + 1, caseid=caseid, cards=[c for c, _ in echo[k]], cards_listed=False)
        if end_of_job:
            case.failure = CaseFailure(case.index, caseid, "not_run", "DATCOM printed no results for this case")
        cases.append(case)
    if not end_of_job:
        _mark_crash(cases, echo)
    return DatcomOutput(cases=cases, end_of_job=end_of_job, source=name)


#: Lines only the program itself prints, in its print layout (carriage-control column first): the
#: banner, the input-error legend, the card echo and the case listing.
_PROGRAM_LINES = re.compile(
    r"^(?:\s+\*\s+USAF STABILITY AND CONTROL\s+DIGITAL DATCOM\s+\*"
    r"|[ 01]\s+CONERR - INPUT ERROR CHECKING"
    r"|[ 01]\*+\s+INPUT DATA CARDS\s+\*+"
    r"|[ 01]\s+" + re.escape(_CASE_START) + r")\s*$")


def _is_datcom_output(lines: list[str]) -> bool:
    """True for text the DATCOM program printed; a file that merely mentions DATCOM, or quotes
    its messages, is not."""
    return any(_PROGRAM_LINES.match(ln) for ln in lines)


def _read_echo(lines: list[str]) -> list[list[tuple[str, str]]]:
    """Cards of the ``INPUT DATA CARDS`` echo, per case, with the marker printed right of each card."""
    try:
        i = next(i for i, ln in enumerate(lines) if "INPUT DATA CARDS" in ln)
    except StopIteration:
        return []
    cases: list[list[tuple[str, str]]] = [[]]
    for ln in lines[i + 1:]:
        if _CASE_START in ln:
            break
        if not ln.strip():
            continue
        card, marker = _strip_cc(ln), ln[81:].strip()
        cases[-1].append((card, marker))
        if card.startswith("NEXT CASE"):
            cases.append([])
    return [c for c in cases if c]


def _case_cards(seg: list[str]) -> tuple[list[tuple[str, bool]], int]:
    """Cards listed at the top of a case segment, each with a flag "DATCOM marked it",
    and the index in ``seg`` where the results begin."""
    cards: list[tuple[str, bool]] = []
    flagged = False
    i = 0
    while i < len(seg):
        ln = seg[i]
        if i == 0 and ln.strip() == "0":
            i += 1
            continue
        card = _strip_cc(ln)
        if card.strip() == "ERROR IN CARD BELOW":
            flagged = True
            i += 1
            continue
        if ln[:1] not in (" ", "0") or ln.startswith("0***") or ln.startswith("0ERROR") or "END OF JOB" in ln:
            break
        if not card.strip():
            break
        if flagged and cards and cards[-1][0] == card:
            # DATCOM repeats the card after "ERROR IN CARD BELOW"
            cards[-1] = (card, True)
        else:
            cards.append((card, flagged))
        flagged = False
        i += 1
        if card.startswith("NEXT CASE"):
            break
    # "ERROR IN CARD BELOW" precedes a second copy of the card: keep the flag on it
    return cards, i


def _describe_marker(marker: str) -> str:
    m = re.findall(r"(\d+)\*([A-F])", marker)
    if m:
        parts = [f"{_ERROR_CODES[c]} ({n}x)" for n, c in m if int(n) > 0]
        return "namelist error: " + ", ".join(parts) if parts else marker
    return marker.replace("** ERROR **", "").replace("**", "").strip()


def _read_results(case: DatcomCase, seg: list[str], start: int, echo_cards: list[tuple[str, str]]) -> None:
    reasons: list[tuple[str, str, str | None]] = []  # kind, reason, card
    flagged_cards = [c for c, _ in _case_cards(seg)[0] if _]
    condition: FlightCondition | None = None
    i = start
    n = len(seg)
    while i < n:
        ln = seg[i]
        s = ln.strip()
        if "CHARACTERISTICS AT ANGLE OF ATTACK AND IN SIDESLIP" in ln:
            table, i = _read_table(seg, i, "static")
            if table is not None:
                case.static.append(table)
                condition = table.condition
            continue
        if s == "DYNAMIC DERIVATIVES" and i > 0 and "AUTOMATED STABILITY" in seg[i - 1]:
            table, i = _read_table(seg, i, "dynamic")
            if table is not None:
                case.dynamic.append(table)
            continue
        if "FLIGHT CONDITIONS" in ln and i + 4 < n:
            condition = _condition(seg[i + 4], seg[i + 3])
        elif s == "BASIC BODY PROPERTIES":
            props = _body_properties(seg, i)
            if props and condition is not None:
                case.body_properties[(condition.altitude, condition.mach)] = props
        elif "THIS CASE NOT RUN" in ln:
            marked = [(c, m) for c, m in echo_cards if m]
            what = "; ".join(f"{_describe_marker(m)}: '{c.strip()}'" for c, m in marked)
            card = flagged_cards[0] if flagged_cards else (marked[0][0] if marked else None)
            reasons.append(("not_run", "DATCOM did not run this case (ERROR(S), THIS CASE NOT RUN)"
                            + (f" - {what}" if what else ""), card))
        elif "NAMELIST INPUT ERROR" in ln:
            card = _strip_cc(seg[i + 1]) if i + 1 < n else None
            var = None
            if i + 2 < n and "^" in seg[i + 2] and card:
                col = seg[i + 2].index("^") - 1
                m = re.match(r"[A-Z0-9]+", card[col:]) if 0 <= col < len(card) else None
                var = m.group(0) if m else None
            what = f"variable {var} is not in the namelist" if var else s.lstrip("0*").strip()
            reasons.append(("namelist_error", f"namelist input error: {what}", card))
        elif "EXECUTION TERMINATING" in ln:
            if not any(k == "namelist_error" for k, _, _ in reasons):
                reasons.append(("namelist_error", s.lstrip("0*").strip(), None))
        elif "THIS CASE ABORTED" in ln:
            why = [x.strip().lstrip("0") for x in seg[max(start, i - 3):i] if "ERROR" in x]
            reasons.append(("aborted", "DATCOM aborted the case: " + ("; ".join(why) or s.lstrip("0")), None))
        elif "LOOP = 1 AND NALT IS NOT EQUAL TO NMACH" in ln:
            reasons.append(("grid_reduced", "LOOP=1 with NALT different from NMACH: DATCOM reduced the grid to "
                            "the first Mach number and altitude only (use LOOP=2.0)", None))
        elif "ANALYSIS TERMINATED AT ALPHA" in ln or s.startswith("ERROR") or s.startswith("0ERROR") \
                or "*NOTE**" in s:
            case.warnings.append(s.lstrip("0"))
        i += 1
    for c, m in echo_cards:
        if m and not any(k == "not_run" for k, _, _ in reasons):
            case.warnings.append(f"{_describe_marker(m)}: '{c.strip()}'")
    bad = [t for t in case.static + case.dynamic if t.has_invalid()]
    if bad:
        t = bad[0]
        reasons.append(("invalid_values", f"Inf/NaN in {len(bad)} table(s), first in {t.configuration} at "
                        f"Mach {t.condition.mach:g}, altitude {t.condition.altitude:g}: the input is "
                        "inconsistent (e.g. incomplete $WGSCHR section data)", None))
    if reasons:
        kind, reason, card = reasons[0]
        extra = [r for _, r, _ in reasons[1:] if r != reason]
        if extra:
            reason += "; also: " + "; ".join(extra)
        case.failure = CaseFailure(case.index, case.caseid, kind, reason, card)


_ASYMMETRIC_NAMELISTS = ("WGSCHR", "HTSCHR", "VTSCHR", "VFSCHR", "SYMFLP", "ASYFLP", "CONTAB", "TRNJET", "HYPEFF",
                         "LARWB", "TVTPAN", "TWOMOP", "JETPWR", "PROPWR", "GRNDEF", "EXPR")
_ZERO_WHEN_SYMMETRIC = ("ALIW", "ALIH", "ZCG", "TWISTA")


def symmetric_cards(cards: list[str]) -> bool:
    """True when the input cards describe a configuration that is symmetric in pitch.

    That is the case for every rocket: ``$BODY`` without ``ZU``/``ZL`` (camber),
    fins with symmetric NACA sections (``NACA-x-4-00tt``) and no section
    namelist, no incidence or twist (``ALIW``, ``ALIH``, ``TWISTA``, ``ZCG`` zero
    or absent) and no flap, jet, power or ground-effect namelist. Anything else
    (the aircraft samples, a cambered body) may have CN ≠ 0 at α = 0.
    """
    text = "\n".join(c for c in cards if c.strip()[:1] == "$" or c[:1] == " ") + "\n"
    for card in cards:
        if card.startswith("NACA") and not re.match(r"NACA[- ][WHVF][- ]4[- ]00\d\d\s*$", card.strip()):
            return False
    try:
        from gncsim.aero.datcom.cards import read_namelists

        namelists: dict = {}
        for case in read_namelists(text):
            for name, values in case.items():
                if name != "_cards":
                    namelists.setdefault(name, {}).update(values)
    except (ValueError, TypeError):
        return False
    if any(name in namelists for name in _ASYMMETRIC_NAMELISTS):
        return False
    body = namelists.get("BODY", {})
    if "ZU" in body or "ZL" in body:
        return False
    for values in namelists.values():
        for var in _ZERO_WHEN_SYMMETRIC:
            v = values.get(var, 0.0)
            if not isinstance(v, float) or v != 0.0:
                return False
    return True


def _flag_zero_alpha_cn(case: DatcomCase) -> None:
    """Record every static table whose CN at α = 0 is printed non-zero."""
    for t in case.static:
        rows = np.flatnonzero(t.alpha == 0.0)
        if not len(rows):
            continue
        cn = float(t.column("CN")[rows[0]])
        if math.isfinite(cn) and cn != 0.0:
            c = t.condition
            case.zero_alpha_cn.append((t.configuration, c.mach, c.altitude, cn))
    if case.zero_alpha_cn:
        config, mach, alt, cn = case.zero_alpha_cn[0]
        more = len(case.zero_alpha_cn) - 1
        case.warnings.append(
            f"CN = {cn:g} at alpha = 0 in {config} at Mach {mach:g}, altitude {alt:g}"
            + (f" (and {more} more table{'s' if more > 1 else ''})" if more else "")
            + ": a symmetric configuration has CN = 0 there, so the alpha = 0 row (and CLA) of these tables "
            "is wrong. DATCOM does this when the alpha schedule is too coarse: give at least four angles of attack")


def _condition(values_line: str, units_line: str) -> FlightCondition:
    vals = {name: _number(values_line[a:b]) for name, a, b in _CONDITION_FIELDS}
    words = units_line.split()
    return FlightCondition(**vals, units=words[0] if words else "")


def _read_table(seg: list[str], i: int, kind: str) -> tuple[Table | None, int]:
    """Read the table whose title line is ``seg[i]``; return it and the index after it."""
    n = len(seg)
    configuration = seg[i + 1].strip() if i + 1 < n else ""
    j = i + 2
    titles: list[str] = []
    while j < n and "FLIGHT CONDITIONS" not in seg[j]:
        if seg[j].strip():
            titles.append(seg[j].strip())
        j += 1
        if j - i > 12:
            return None, i + 1
    if j + 4 >= n:
        return None, i + 1
    caseid = titles[-1] if titles else ""
    condition = _condition(seg[j + 4], seg[j + 3])
    columns, slices = (STATIC_COLUMNS, _STATIC_SLICES) if kind == "static" else (DYNAMIC_COLUMNS, _DYNAMIC_SLICES)
    units = "DEGREE"
    k = j + 5
    while k < n and k < j + 12:
        words = seg[k][1:].split()
        if "(PER RADIAN)" in seg[k]:
            units = "RADIAN"
        if words[:2] == [columns[0], columns[1]]:
            break
        k += 1
    else:
        return None, j + 5
    k += 1
    if k < n and seg[k].strip() == "0":
        k += 1
    rows: list[list[str]] = []
    while k < n:
        ln = seg[k].ljust(slices[-1][1])
        head = ln[slices[0][0]:slices[0][1]].strip()
        if ln[0] == " " and "." in head and _is_number(head):
            rows.append([ln[a:b].strip() for a, b in slices])
        elif not (ln[0] == " " and head == "NDM"):  # NALPHA larger than the ALSCHD list prints NDM rows (ex1)
            break
        k += 1
    values = np.array([[_number(c) for c in row] for row in rows], dtype=float).reshape(len(rows), len(columns))
    extra = titles[:-1]
    return Table(kind, configuration, caseid, condition, units, columns, values, rows, extra), k


def _body_properties(seg: list[str], i: int) -> dict | None:
    for ln in seg[i + 1:i + 6]:
        words = ln.split()
        if len(words) == len(_BODY_PROPERTY_NAMES) and _is_number(words[0]):
            return {name: _number(w) for name, w in zip(_BODY_PROPERTY_NAMES, words)}
    return None


def _mark_crash(cases: list[DatcomCase], echo: list[list[tuple[str, str]]]) -> None:
    """The file ends without END OF JOB: the case running at that point, and any after it, failed."""
    long_cards = [c for case in echo for c, _ in case if len(c) >= 80 and c[79] != " "]
    hint, card = "", None
    if long_cards:
        card = long_cards[0]
        hint = (" A card fills all 80 columns, so its end (probably the '$' that closes the namelist) was cut "
                "off and the namelist never closed")
    reason = "the output ends before END OF JOB: DATCOM stopped with a runtime error." + hint
    if not cases:
        cases.append(DatcomCase(index=1, failure=CaseFailure(1, "", "crashed", reason, card)))
        return
    for case in cases:
        if case.failure is None and (case is cases[-1] or not case.cards_listed):
            case.failure = CaseFailure(case.index, case.caseid, "crashed", reason, card)
