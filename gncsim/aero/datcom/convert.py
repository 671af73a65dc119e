"""Conversion of DATCOM tables into the simulator's :class:`~gncsim.aero.tables.AeroTables`.

The flight plant uses a per-fin component model (paper §IV.B): the body
gives a normal force at its centre of pressure, every fin panel gives a
normal force from its own local Mach and α. DATCOM's ``BUILD`` output has
what is needed to separate them:

* **body** — the ``BODY ALONE`` configuration: CN(α) and the CP station
  ``x = XCG − XCP·CBARR`` (XCP = CM/CN in CBARR, positive forward,
  FORMAT.md §4.4).
* **fins** — the difference ``WING-BODY − BODY ALONE``. The "wing" is the fin
  pair in the pitch plane at the full α, so one panel carries half of the
  difference (including the lift it carries onto the body). For 4 fins the
  upper/lower fins add no pitch-plane force (FORMAT.md §3.7), so the full
  configuration may stand in for the wing-body where the latter is missing.
  The fin CP comes from the difference of the moments about the same XCG,
  ``x_f = XCG − CBARR·ΔCM/ΔCN`` at the first α > 0 (the small-angle value
  that sets the static margin; ``AeroTables`` holds one fin CP per Mach. At
  larger α the ratio drifts aft by up to 1 cm on the test rocket, partly
  because DATCOM's moment transfer is not CN-based, FORMAT.md §4.4).
* **axial force** — the configuration that matches the fin count (the full
  4-fin configuration for 4 fins, wing-body for 2). Motor on removes DATCOM's
  base drag (``PART`` pages) from CA; without those pages CA is the same.

Small angles
------------
DATCOM prints the slope at α = 0 (``CNα = CLA + CD`` there), which differs
from the secant to the first tabulated α (the body's vortex lift grows with
α). So that the simulator's small-α queries see DATCOM's α = 0 slope, a row at
``slope_point_deg`` (default 0.25°) is inserted: the first tabulated row
(α₁, 2° in gncsim's decks) scaled by ``CNα·α / CN(α₁)`` of the whole rocket,
body and fins alike, with the CPs of α₁ and CA interpolated. The whole rocket
then has DATCOM's α = 0 slope *and* DATCOM's printed CP at α₁
(:func:`printed_cp`), the one CP gncsim calls "the DATCOM CP". Taking the body's
and the fins' own α = 0 slopes instead would put the small-α CP up to 1.5
calibres aft of DATCOM's printed CP above Mach 1 (the body's α = 0 slope comes
without the cross-flow lift that its α₁ CP includes). The price is the split
between body and fins at α → 0, which is that of α₁: above Mach 1 the fins
carry less of the slope than DATCOM's α = 0 build-up implies (Calisto: 13 %
less at Mach 2, 18 % at Mach 3), the body correspondingly more.

Transonic rows
--------------
Between STMACH and TSMACH DATCOM prints incomplete tables (CL and CLA only,
CD at α = 0; FORMAT.md §5). A Mach row missing any value of a quantity is
replaced by linear interpolation across Mach between the complete rows of the
same configuration (held constant beyond the ends). For CA the interpolated
row is shifted to DATCOM's own α = 0 value where one was printed, which
keeps the transonic drag rise; the 4-fin configuration, which gets no
transonic drag at all, takes the wing-body's change of CA0 instead. The Mach numbers filled are listed in
``notes["datcom"]["filled"]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from gncsim.aero.datcom.parser import DatcomOutput, Table
from gncsim.aero.tables import AeroTables
from gncsim.errors import GncsimInputError
from gncsim.vehicle.geometry import RocketGeometry

__all__ = ["to_aero_tables", "configuration_key", "printed_cp"]

_QUANTITIES = ("CN", "CM", "CA", "XCP", "CD", "CLA")


def configuration_key(name: str) -> str | None:
    """Map a printed configuration name to ``"body"``, ``"wb"``, ``"full"`` or None."""
    n = " ".join(name.upper().split())
    if "BODY ALONE" in n:
        return "body"
    if n == "WING-BODY CONFIGURATION":
        return "wb"
    if n == "WING-BODY-VERTICAL TAIL-VENTRAL FIN CONFIGURATION":
        return "full"
    return None


class _Config:
    """Rows of one configuration at one altitude: α (deg) → values, per Mach."""

    def __init__(self) -> None:
        self.rows: dict[float, dict[float, dict[str, float]]] = {}
        self.ref: dict[float, tuple[float, float]] = {}  # mach -> (xcg, cbarr)

    def add(self, t: Table) -> None:
        m = t.condition.mach
        scale = 1.0 if t.deriv_units == "RADIAN" else 180.0 / math.pi
        per_mach = self.rows.setdefault(m, {})
        self.ref[m] = (t.condition.xcg, t.condition.cbarr)
        for r in range(t.values.shape[0]):
            a = float(t.values[r, 0])
            vals = {q: float(t.column(q)[r]) for q in _QUANTITIES}
            vals["CLA"] *= scale
            if a < 0.0:
                if -a in per_mach:
                    continue
                a = -a
                vals["CN"], vals["CM"] = -vals["CN"], -vals["CM"]
            old = per_mach.get(a)
            if old is None or sum(np.isfinite(list(vals.values()))) > sum(np.isfinite(list(old.values()))):
                per_mach[a] = vals

    def array(self, q: str, machs: np.ndarray, alphas: np.ndarray) -> np.ndarray:
        out = np.full((len(machs), len(alphas)), np.nan)
        for i, m in enumerate(machs):
            rows = self.rows.get(float(m), {})
            for j, a in enumerate(alphas):
                if float(a) in rows:
                    out[i, j] = rows[float(a)][q]
        return out


def _fill_across_mach(q: np.ndarray, machs: np.ndarray, what: str, filled: dict, keep_alpha0: bool = False) -> np.ndarray:
    """Replace incomplete Mach rows by linear interpolation between the complete ones."""
    q = q.copy()
    complete = np.all(np.isfinite(q), axis=1)
    if complete.all():
        return q
    if not complete.any():
        raise GncsimInputError(f"DATCOM printed no complete {what} row at any Mach number")
    good = machs[complete]
    for i in np.flatnonzero(~complete):
        row = np.array([np.interp(machs[i], good, q[complete, j]) for j in range(q.shape[1])])
        if keep_alpha0 and np.isfinite(q[i, 0]):
            row += q[i, 0] - row[0]
        q[i] = row
        filled.setdefault(what, []).append(float(machs[i]))
    return q


def _fill_vector(v: np.ndarray, machs: np.ndarray, what: str, filled: dict) -> np.ndarray:
    ok = np.isfinite(v)
    if ok.all() or not ok.any():
        return v
    out = v.copy()
    out[~ok] = np.interp(machs[~ok], machs[ok], v[ok])
    filled.setdefault(what, []).extend(float(m) for m in machs[~ok])
    return out


def printed_cp(table: Table) -> float:
    """DATCOM's centre of pressure of one printed configuration, m from the nose tip.

    This is the one definition of "the DATCOM CP" in gncsim:
    ``x = XCG − XCP·CBARR`` at the first tabulated α > 0, with DATCOM's own
    printed XCP (``CM/CN`` in CBARR, positive forward; ``CM/CN`` where XCP is
    not printed). :func:`to_aero_tables` builds tables whose small-α CP
    (:meth:`AeroTables.cp`) is this value for the configuration the
    simulator flies, ``gncsim datcom --run`` prints it, and ``docs/aero.md``
    compares the estimator against it.

    DATCOM prints no XCP at α = 0 (``******``), and its α = 0 CMA is not
    consistent for the supersonic body alone (FORMAT.md §4.4), so the CP at
    α → 0 cannot be taken from the α = 0 row.

    Parameters
    ----------
    table : Table
        A static table with α = 0 and at least one α > 0.

    Returns
    -------
    float
        The CP station, or NaN when the table has no α > 0 with a number.
    """
    alpha = table.alpha
    positive = np.flatnonzero(np.isfinite(alpha) & (alpha > 0.0))
    if not len(positive):
        return math.nan
    i = positive[np.argmin(alpha[positive])]
    ratio = float(table.column("XCP")[i])
    if not math.isfinite(ratio):
        cn, cm = float(table.column("CN")[i]), float(table.column("CM")[i])
        ratio = cm / cn if cn else math.nan
    c = table.condition
    return c.xcg - ratio * c.cbarr


def _cp_station(cn: np.ndarray, cm: np.ndarray, xcp: np.ndarray, xcg: np.ndarray, cbarr: np.ndarray) -> np.ndarray:
    """CP station from the nose tip: XCG − XCP·CBARR, with XCP = CM/CN where not printed."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.isfinite(xcp), xcp, cm / cn)
    return xcg[:, None] - ratio * cbarr[:, None]


def to_aero_tables(
    output: DatcomOutput | Sequence[DatcomOutput],
    geometry: RocketGeometry,
    *,
    altitude: float | None = None,
    slope_point_deg: float | None = 0.25,
    use_body_damping: bool = False,
) -> AeroTables:
    """Build the simulator's aero tables from DATCOM output.

    Parameters
    ----------
    output : DatcomOutput or sequence of DatcomOutput
        Parsed output of a ``BUILD`` run (body alone and wing-body printed).
        Several outputs are merged; where two give the same configuration,
        Mach and α, the row with more values wins (e.g. a ``BUILD`` run with
        default STMACH/TSMACH plus a complete-tables run).
    geometry : RocketGeometry
        The rocket the deck was written for (fin count, fin CP radius,
        reference area and length).
    altitude : float, optional
        Altitude whose tables are used (the nearest printed); default the lowest.
        CN and CM do not depend on altitude in DATCOM, CA only slightly.
    slope_point_deg : float or None
        Angle at which a row with DATCOM's α = 0 slope is inserted; None to
        keep DATCOM's α grid as is.
    use_body_damping : bool
        Put DATCOM's body-alone CMQ into ``body_cmq``. Off by default: for the
        test rocket DATCOM's body CMQ is about five times the fins' own
        damping, which the per-fin model already produces; the value is kept
        in ``notes`` either way.

    Returns
    -------
    AeroTables
        ``source="datcom"``; α from 0 in rad; one fin set (or none).

    Raises
    ------
    GncsimInputError
        A failed case, a missing body-alone or wing-body table (run with
        ``BUILD``), no α = 0 row, or fins DATCOM cannot represent.
    """
    outputs = [output] if isinstance(output, DatcomOutput) else list(output)
    for o in outputs:
        o.raise_for_failures()
        for c in o.cases:
            if c.zero_alpha_cn:
                config, mach, alt, cn = c.zero_alpha_cn[0]
                raise GncsimInputError(
                    f"DATCOM case {c.index}: CN = {cn:g} at α = 0 in {config} at Mach {mach:g} (a symmetric "
                    "rocket has CN = 0 there), so its α = 0 slope is wrong too. DATCOM does this with a coarse α "
                    "schedule: run it again with at least four angles of attack", file=o.source)
    n_fins = geometry.fin_sets[0].count if geometry.fin_sets else 0
    if len(geometry.fin_sets) > 1 or n_fins not in (0, 2, 4):
        raise GncsimInputError("DATCOM tables can only describe one set of 2 or 4 fins", field="fins")

    tables = [t for o in outputs for t in o.static_tables()]
    alts = sorted({t.condition.altitude if math.isfinite(t.condition.altitude) else 0.0 for t in tables
                   if configuration_key(t.configuration) == "body"})
    if not alts:
        raise GncsimInputError("the DATCOM output has no body-alone table: write the deck with BUILD",
                               file=outputs[0].source)
    alt = alts[0] if altitude is None else min(alts, key=lambda h: abs(h - altitude))
    configs: dict[str, _Config] = {}
    for t in tables:
        key = configuration_key(t.configuration)
        h = t.condition.altitude if math.isfinite(t.condition.altitude) else 0.0
        if key is not None and h == alt:
            configs.setdefault(key, _Config()).add(t)
    body = configs["body"]
    pitch_keys = [k for k in (("wb", "full") if n_fins == 4 else ("wb",)) if k in configs] if n_fins else []
    if n_fins and not pitch_keys:
        raise GncsimInputError("the DATCOM output has no wing-body table: write the deck with BUILD",
                               file=outputs[0].source)
    axial_key = {0: "body", 2: "wb", 4: "full"}[n_fins]
    if axial_key not in configs:
        axial_key = pitch_keys[0] if pitch_keys else "body"

    machs = np.array(sorted(body.rows), dtype=float)
    alpha_sets = [set(r) for r in body.rows.values()]
    alphas = np.array(sorted(set.intersection(*alpha_sets)), dtype=float)
    alphas = alphas[alphas >= 0.0]
    if len(alphas) < 2 or alphas[0] != 0.0:
        raise GncsimInputError("DATCOM tables need α = 0 and at least one positive α", file=outputs[0].source)
    filled: dict[str, list[float]] = {}
    xcg = np.array([body.ref[m][0] for m in machs])
    cbarr = np.array([body.ref[m][1] for m in machs])

    def quantities(cfg: _Config, name: str) -> dict[str, np.ndarray]:
        q = {k: cfg.array(k, machs, alphas) for k in _QUANTITIES}
        q["CN"][:, 0] = np.where(np.isfinite(q["CN"][:, 0]), q["CN"][:, 0], 0.0)
        q["CM"][:, 0] = np.where(np.isfinite(q["CM"][:, 0]), q["CM"][:, 0], 0.0)
        q["CA"][:, 0] = np.where(np.isfinite(q["CA"][:, 0]), q["CA"][:, 0], q["CD"][:, 0])
        slope = q["CLA"][:, 0] + q["CD"][:, 0]
        # a transonic slope next to interpolated CN(α) rows would put a kink in CN: interpolate it too
        slope = np.where(np.all(np.isfinite(q["CN"]), axis=1), slope, np.nan)
        q["slope"] = slope
        return q

    qb = quantities(body, "body")
    # complete CN/CM rows are kept, others interpolated across Mach
    xb = _cp_station(qb["CN"], qb["CM"], qb["XCP"], xcg, cbarr)
    xb[:, 0] = xb[:, 1]
    cnb = _fill_across_mach(qb["CN"], machs, "body CN", filled)
    xb = _fill_across_mach(xb, machs, "body CP", filled)
    slope_b = _fill_vector(qb["slope"], machs, "body CN slope", filled)

    n_sets = 1 if n_fins else 0
    fin_cn = np.zeros((n_sets, len(machs), len(alphas)))
    fin_xcp = np.zeros((n_sets, len(machs)))
    fin_rcp = np.zeros(n_sets)
    slope_f = np.zeros(len(machs))
    if n_fins:
        qs = [quantities(configs[k], k) for k in pitch_keys]
        cn_p, cm_p, sl_p = qs[0]["CN"].copy(), qs[0]["CM"].copy(), qs[0]["slope"].copy()
        for alt_q in qs[1:]:  # the full configuration stands in where the wing-body row is incomplete
            for i in range(len(machs)):
                if not np.all(np.isfinite(cn_p[i])) and np.all(np.isfinite(alt_q["CN"][i])):
                    cn_p[i], cm_p[i] = alt_q["CN"][i], alt_q["CM"][i]
                if not np.isfinite(sl_p[i]):
                    sl_p[i] = alt_q["slope"][i]
        # differences against the (Mach-filled) body, whose moment is rebuilt from its CN and CP
        dcn = cn_p - cnb
        dcm = cm_p - cnb * (xcg[:, None] - xb) / cbarr[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            xf = xcg - cbarr * dcm[:, 1] / dcn[:, 1]
        xf[~np.isfinite(xf)] = np.nan
        dcn[~np.all(np.isfinite(dcn), axis=1)] = np.nan
        fin_cn[0] = _fill_across_mach(0.5 * dcn, machs, "fin CN", filled)
        fin_xcp[0] = _fill_vector(xf, machs, "fin CP", filled)
        slope_f = 0.5 * (_fill_vector(sl_p, machs, "pitch-plane CN slope", filled) - slope_b)
        f = geometry.fin_sets[0]
        fin_rcp[0] = f.body_radius + f.mac_span_position

    qa = quantities(configs[axial_key], axial_key)
    ca = _fill_across_mach(qa["CA"], machs, f"{axial_key} CA", filled, keep_alpha0=True)
    if axial_key == "full" and "wb" in configs:
        # DATCOM has no transonic drag method for the upper/lower fins: where the 4-fin CA0 is missing,
        # add the wing-body's own transonic change of CA0 to the interpolated 4-fin row
        complete = np.all(np.isfinite(qa["CA"]), axis=1)
        ca0_wb = _Config.array(configs["wb"], "CA", machs, alphas[:1])[:, 0]
        ca0_wb = np.where(np.isfinite(ca0_wb), ca0_wb, _Config.array(configs["wb"], "CD", machs, alphas[:1])[:, 0])
        ref = complete & np.isfinite(ca0_wb)
        for i in np.flatnonzero(~complete & ~np.isfinite(qa["CA"][:, 0]) & np.isfinite(ca0_wb)):
            if ref.any():
                ca[i] += ca0_wb[i] - np.interp(machs[i], machs[ref], ca0_wb[ref])
    base = np.full(len(machs), np.nan)
    for o in outputs:
        for c in o.cases:
            for (h, m), props in c.body_properties.items():
                if h == alt and float(m) in set(machs.tolist()):
                    base[np.searchsorted(machs, m)] = props.get("base_drag", np.nan)
    have_base = bool(np.isfinite(base).any())
    base = _fill_vector(base, machs, "base drag", filled) if have_base else np.zeros(len(machs))

    alpha_rad = np.radians(alphas)
    a_s = math.radians(slope_point_deg) if slope_point_deg else None
    if a_s is not None and 0.0 < a_s < alpha_rad[1]:
        frac = a_s / alpha_rad[1]
        # the first tabulated row scaled down to DATCOM's α = 0 slope: body and fins keep their shares
        # and CPs of that row, so the whole rocket has CNα = CLA + CD (α = 0) and the CP DATCOM prints at
        # the first α > 0 (printed_cp)
        slope = slope_b + 2.0 * slope_f
        cn_first = cnb[:, 1] + (2.0 * fin_cn[0, :, 1] if n_sets else 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(cn_first > 0.0, slope * alpha_rad[1] / cn_first, np.nan) * frac
        if not np.all(np.isfinite(scale)):
            bad = machs[~np.isfinite(scale)]
            raise GncsimInputError(f"DATCOM's normal force at the first α > 0 is not positive at Mach "
                                   f"{', '.join(f'{m:g}' for m in bad)}", file=outputs[0].source)
        alpha_rad = np.insert(alpha_rad, 1, a_s)
        cnb = np.insert(cnb, 1, cnb[:, 1] * scale, axis=1)
        xb = np.insert(xb, 1, xb[:, 1], axis=1)
        ca = np.insert(ca, 1, ca[:, 0] + frac * (ca[:, 1] - ca[:, 0]), axis=1)
        fin_cn = np.insert(fin_cn, 1, fin_cn[:, :, 1] * scale[None, :], axis=2) if n_sets else np.zeros(
            (0, len(machs), len(alpha_rad)))
    elif not n_sets:
        fin_cn = np.zeros((0, len(machs), len(alpha_rad)))

    cmq = None
    dyn = {}
    for o in outputs:
        for c in o.cases:
            for t in c.dynamic:
                key = configuration_key(t.configuration)
                if key and (t.condition.altitude == alt or not math.isfinite(t.condition.altitude)):
                    dyn.setdefault(key, {})[float(t.condition.mach)] = {
                        q: float(t.column(q)[0]) for q in ("CMQ", "CLQ", "CMAD") if t.values.shape[0]}
    if use_body_damping and "body" in dyn:
        v = np.array([dyn["body"].get(float(m), {}).get("CMQ", np.nan) for m in machs])
        if np.isfinite(v).any():
            cmq = _fill_vector(v, machs, "body CMQ", filled)

    notes = {"datcom": {
        "altitude": alt, "xcg": xcg.tolist(), "pitch_configuration": pitch_keys, "axial_configuration": axial_key,
        "filled": {k: sorted(set(v)) for k, v in filled.items()},
        "base_drag": base.tolist() if have_base else None,
        "slope_point_deg": slope_point_deg if (a_s is not None and len(alpha_rad) > len(alphas)) else None,
        "dynamic": {k: {str(m): v for m, v in d.items()} for k, d in dyn.items()},
    }}
    return AeroTables(
        mach=machs, alpha=alpha_rad, body_cn=cnb, body_xcp=xb, fin_cn=fin_cn, fin_xcp=fin_xcp, fin_rcp=fin_rcp,
        ca_power_off=ca, ca_power_on=ca - base[:, None], reference_area=geometry.reference_area,
        reference_length=geometry.diameter, fin_counts=(n_fins,) if n_fins else (), body_cmq=cmq,
        source="datcom", notes=notes,
    )
