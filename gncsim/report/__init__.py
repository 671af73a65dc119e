"""``gncsim report``: one self-contained HTML report (and KML, PDF) from output folders.

* :mod:`.sources` — readers of the files commands write, with clear errors;
* :mod:`.kinds` — the section kinds (flight, Monte Carlo, sweep, comparison) and their loaders;
* :mod:`.rocket`, :mod:`.drawing` — the rocket part: tables, figures, the to-scale side view;
* :mod:`.figures` — embedded figures (``data:`` URIs);
* :mod:`.render` — jinja2 rendering and the atomic write;
* :mod:`.kml` — KML for Google Earth; :mod:`.pdf` — printing with headless Chromium.
"""

from .render import Report, build_report, render_report, write_report

__all__ = ["Report", "build_report", "render_report", "write_report", "report_command"]


def report_command(directories, output="report.html", *, title=None, pdf=False, kml=False) -> list:
    """``gncsim report DIR [DIR ...] [-o report.html] [--title TEXT] [--pdf] [--kml]``.

    Returns
    -------
    list of Path
        The files written (the HTML, then the KML and PDF if asked for).

    Raises
    ------
    GncsimInputError
        For a bad folder or file, an unwritable output, or ``--pdf`` without Chromium.
    """
    from pathlib import Path

    from ..errors import GncsimInputError
    from .pdf import print_pdf, require_chromium

    output = Path(output)
    from .render import check_writable

    check_writable(output)
    exe = require_chromium() if pdf else None  # refuse before anything is written
    report = build_report(directories, title)
    kml_doc = _kml(report, title or report.title) if kml else None
    written = [write_report(render_report(report), output)]
    if kml_doc is not None:
        from .kml import save_document

        try:
            written.append(save_document(kml_doc, output.with_suffix(".kml")))
        except OSError as exc:
            raise GncsimInputError(f"cannot write the KML: {exc.strerror or exc}", file=output.with_suffix(".kml")) from None
    if pdf:
        written.append(print_pdf(output, output.with_suffix(".pdf"), exe=exe))
    return written


def _kml(report, name):
    """One KML document with a folder per section that has positions (flights and Monte Carlo runs)."""
    from ..errors import GncsimInputError
    from .kml import add_flight, add_montecarlo, new_document

    doc = new_document(name)
    count = 0
    for s in report.sections:
        if s.kind.name not in ("flight", "montecarlo"):
            continue
        model = s.rocket.model if s.rocket is not None else None
        if model is None:
            why = s.rocket.problem if s.rocket is not None else "the folder does not name its rocket file"
            raise GncsimInputError(f"--kml needs the launch site from the rocket file: {why}", file=s.folder.path)
        site, c = model.environment.site, s.context
        label = f"{s.title}: {s.rocket.name} ({s.folder.path})"
        if s.kind.name == "flight":
            if c.get("log") is None:
                raise GncsimInputError("--kml needs the flight log (log.parquet or log.csv)", file=s.folder.path)
            add_flight(doc, c["log"], c["summary"], site, name=label, ignition_time_s=model.rocket.ignition_time)
        else:
            add_montecarlo(doc, c["summary"], site, c["landing_east"], c["landing_north"], c["trajectories"], name=label)
        count += 1
    if count == 0:
        raise GncsimInputError("--kml: none of the folders is a flight or a Monte Carlo run")
    return doc
