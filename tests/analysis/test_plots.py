"""Flight plots: attitude angles of the rail convention, unwrapped roll, NaN rows, layout, no backend change."""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gncsim.analysis.plots import (
    FLIGHT_PLOTS,
    _phase_marks,
    attitude_angles,
    equal_scale_3d,
    plot_flight,
    roll_angle,
    unwrap_deg,
)

ROOT = Path(__file__).resolve().parents[2]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _c_bi(elevation_deg: float, heading_deg: float, roll_deg: float) -> np.ndarray:
    """C_BI of the README's rail convention, then a roll about body x (built here, independently)."""
    e, a, r = np.radians([elevation_deg, heading_deg, roll_deg])
    d, up = np.array([math.sin(a), math.cos(a), 0.0]), np.array([0.0, 0.0, 1.0])
    x = math.cos(e) * d + math.sin(e) * up
    y = math.sin(e) * d - math.cos(e) * up
    z = np.cross(x, y)
    return np.vstack([x, math.cos(r) * y + math.sin(r) * z, -math.sin(r) * y + math.cos(r) * z])


def _q_ib(c_bi: np.ndarray) -> np.ndarray:
    """q_IB (scalar first) whose eq. (6) matrix is ``c_bi``: the rotation body → ENU is C_BI^T."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(c_bi.T).as_quat()
    return np.array([w, x, y, z])


@pytest.mark.parametrize("elevation, heading, roll", list(itertools.product(
    [60.0, 80.0, 85.0, 89.5], [0.0, 30.0, 135.0, -100.0, 179.0], [0.0, 45.0, -120.0, 170.0])))
def test_angles_recover_the_attitude_they_were_built_from(elevation, heading, roll):
    ang = attitude_angles(_q_ib(_c_bi(elevation, heading, roll)))[0]
    assert ang[0] == pytest.approx(elevation, abs=1e-9)
    assert ang[1] == pytest.approx(heading, abs=1e-9)
    assert ang[2] == pytest.approx(roll, abs=1e-9)


@pytest.mark.parametrize("heading", [0.0, 30.0, 200.0])
def test_vertical_rail_reads_ninety_degrees_its_heading_and_no_roll(heading):
    ang = attitude_angles(_q_ib(_c_bi(90.0, heading, 0.0)))[0]
    assert ang[0] == pytest.approx(90.0, abs=1e-9)
    assert (ang[1] - heading + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=1e-9)
    assert ang[2] == pytest.approx(0.0, abs=1e-9)


def test_a_spin_is_a_growing_roll_not_a_band():
    roll = np.linspace(0.0, 3600.0 * 3.3, 2000)  # 33 turns in steps of 5.9°
    q = np.array([_q_ib(_c_bi(84.0, 10.0, r)) for r in roll])
    ang = attitude_angles(q)
    assert ang[:, 2] == pytest.approx(roll, abs=1e-7)
    assert ang[:, 0] == pytest.approx(84.0, abs=1e-9) and ang[:, 1] == pytest.approx(10.0, abs=1e-9)


def test_unwrap_skips_nan_rows():
    wrapped = (np.arange(0.0, 2000.0, 37.0) + 180.0) % 360.0 - 180.0
    gappy = wrapped.copy()
    gappy[[3, 4, 20, 21, 22]] = np.nan
    out = unwrap_deg(gappy)
    ok = np.isfinite(gappy)
    assert np.isnan(out[~ok]).all()
    assert out[ok] == pytest.approx(np.arange(0.0, 2000.0, 37.0)[ok], abs=1e-9)


def test_calisto_on_the_rail_and_its_roll_is_the_integral_of_p(calisto_result):
    """Calisto's rail is at 85° heading North: the log's first row reads exactly that, and the
    unwrapped roll angle follows ∫p dt through the ascent (the nose turns slowly)."""
    log, s = calisto_result.flight_log(), calisto_result.summary()
    t = log["time_s"]
    ang = attitude_angles(np.column_stack([log[c] for c in ("q0", "q1", "q2", "q3")]))
    assert ang[0] == pytest.approx([85.0, 0.0, 0.0], abs=1e-9)
    up = t <= s["apogee_time_s"]
    integral = np.radians(roll_angle(t[up], log["p_radps"][up]))
    roll = np.radians(ang[up, 2] - ang[0, 2])
    assert integral[-1] > 40 * 2 * math.pi  # more than 40 turns: a wrapped trace would be a band
    assert np.max(np.abs(roll - integral)) < 1e-3 * integral[-1]


@pytest.mark.parametrize("rate_dps", [0.0, 90.0, -1270.0])
def test_roll_angle_of_a_steady_spin_with_gaps(rate_dps):
    t = np.linspace(0.0, 10.0, 1001)
    p = np.full_like(t, np.radians(rate_dps))
    gap = (t > 4.0) & (t < 5.0)
    p[gap] = np.nan
    roll = roll_angle(t, p)
    assert np.isnan(roll[gap]).all()
    before, after = t <= 4.0, t >= 5.0
    assert roll[before] == pytest.approx(rate_dps * t[before], abs=1e-9)
    # the gap adds nothing: after it the angle carries on from where it stopped
    assert roll[after] == pytest.approx(rate_dps * (t[before][-1] + t[after] - t[after][0]), abs=1e-9)


def _read_png(p: Path) -> bytes:
    data = p.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 5000
    return data


@pytest.mark.filterwarnings("error")
def test_plots_skip_undefined_rows(calisto_result, tmp_path):
    """Under a parachute the log leaves attitude, rates and CG undefined (NaN): the plots draw gaps."""
    from gncsim.dynamics.layout import LOG_COLUMNS
    from gncsim.flight.log import FlightLog

    log = calisto_result.flight_log()
    data = log.data.copy()
    chute = data[:, 0] >= calisto_result.summary()["parachutes"][0]["open_time_s"]
    assert chute.any() and not chute.all()
    for c in ("q0", "q1", "q2", "q3", "p_radps", "q_radps", "r_radps", "xcg_m"):
        data[chute, LOG_COLUMNS.index(c)] = np.nan
    paths = plot_flight(FlightLog(data), tmp_path, title="Calisto")
    assert [p.name for p in paths] == [f"{n}.png" for n in FLIGHT_PLOTS]
    for p in paths:
        _read_png(p)
    ang = attitude_angles(np.column_stack([data[:, LOG_COLUMNS.index(c)] for c in ("q0", "q1", "q2", "q3")]))
    assert np.isnan(ang[chute]).all() and np.isfinite(ang[~chute]).all()


def test_equal_scale_3d_gives_the_three_axes_one_span():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot(projection="3d")
    x, y, z = np.array([-0.3, 0.0]), np.array([0.0, 663.0]), np.array([0.0, 3303.0])
    equal_scale_3d(ax, x, y, z)
    spans = [hi - lo for lo, hi in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    assert spans == pytest.approx([3303.0] * 3)
    assert ax.get_zlim()[0] == 0.0
    for (lo, hi), v in zip((ax.get_xlim(), ax.get_ylim(), ax.get_zlim()), (x, y, z)):
        assert lo <= v.min() and v.max() <= hi


PHASE_TIMES = {
    "calisto": [0.0, 0.37, 3.9, 27.4, 298.2],
    "clustered": [0.0, 0.1, 0.2, 0.3, 0.4, 50.0],
    "end": [0.0, 10.0, 99.0, 99.5, 100.0],
    "spread": [0.0, 20.0, 40.0, 60.0, 80.0],
}


@pytest.mark.parametrize("times", PHASE_TIMES.values(), ids=PHASE_TIMES.keys())
def test_phase_labels_do_not_overlap_or_leave_the_axes(times):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t = np.linspace(0.0, times[-1] + 1.0, 2000)
    phase = np.searchsorted(np.asarray(times), t, side="right").astype(float)  # 1, 2, ... after each time
    fig = Figure(figsize=(8, 4.5))
    ax = fig.subplots()
    ax.plot(t, np.sin(t))
    _phase_marks(ax, {"time_s": t, "phase": np.minimum(phase, 6)})
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    boxes = [a.get_window_extent(canvas.get_renderer()) for a in ax.texts]
    assert len(boxes) == len(set(np.minimum(phase, 6))) - 1
    frame = ax.get_window_extent(canvas.get_renderer())
    for i, b in enumerate(boxes):
        assert frame.x0 - 1 <= b.x0 and b.x1 <= frame.x1 + 1 and frame.y0 <= b.y0 and b.y1 <= frame.y1 + 1
        for c in boxes[i + 1:]:
            assert not b.overlaps(c)


def test_plotting_leaves_the_backend_alone_and_the_cli_needs_no_display(tmp_path, calisto_path):
    """The library draws without choosing a backend; the command forces Agg even when the
    environment asks for a GUI backend and there is no display."""
    code = (
        "import matplotlib; matplotlib.use('svg')\n"
        "import numpy as np\n"
        "from gncsim.build import load_model, build_plant\n"
        "from gncsim.flight.simulation import simulate\n"
        "from gncsim.analysis.plots import plot_flight\n"
        "from gncsim.analysis import dispersion_plots\n"
        f"r = simulate(build_plant(load_model({str(calisto_path)!r})))\n"
        f"plot_flight(r.flight_log(), {str(tmp_path / 'lib')!r})\n"
        f"dispersion_plots.plot_apogee_histogram(np.array([1.0, 2.0, 3.0]), {str(tmp_path / 'h.png')!r})\n"
        "assert matplotlib.get_backend() == 'svg', matplotlib.get_backend()\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MPLBACKEND")}
    env["PYTHONPATH"] = str(ROOT)
    lib = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert lib.returncode == 0, lib.stderr
    assert all((tmp_path / "lib" / f"{n}.png").is_file() for n in FLIGHT_PLOTS)
    cli = subprocess.run([sys.executable, "-m", "gncsim.cli", "fly", str(calisto_path), "--plots", "--no-log",
                          "--out", str(tmp_path / "cli")], capture_output=True, text=True,
                         env={**env, "MPLBACKEND": "TkAgg"}, timeout=600)
    assert cli.returncode == 0, cli.stderr
    for n in FLIGHT_PLOTS:
        _read_png(tmp_path / "cli" / f"{n}.png")
