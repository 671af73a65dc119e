"""Peak memory of the end of a large Monte Carlo run: results file, summary and plots.

The part files of a real run (``--from DIR``, a finished ``gncsim montecarlo`` folder) are
replicated, with new sample indices, into a run of ``--n`` samples (the flights themselves
are not flown again: their memory is one batch per worker, whatever ``n``). Then, each in
a fresh process, the end of the run is done two ways:

* ``loaded``: every part concatenated into one table, written, converted to numpy
  columns, summarised and plotted (what the code did before streaming);
* ``streamed``: ``results.parquet`` and ``results.csv`` written chunk by chunk from the
  parts (:meth:`ResultStore.write_results`), the summary and plots read column by column
  (:class:`ParquetColumns`).

Prints the peak resident memory above the process's memory after its imports, the time,
and whether both give the same summary, apogee and landing statistics (they must).

Run: ``python benchmarks/montecarlo_memory.py --from montecarlo-calisto_montecarlo --n 20000 100000``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, resource, sys, time
from pathlib import Path
import numpy as np
import matplotlib
matplotlib.use("Agg")
from gncsim.analysis.statistics import summarize
from gncsim.analysis.dispersion_plots import plot_apogee_histogram, plot_landing
from gncsim.dispersion.batch import OUTCOME_KEYS
from gncsim.dispersion.store import ParquetColumns, ResultStore

mode, run = sys.argv[1], Path(sys.argv[2])
def rss_mb():
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
base = rss_mb()
t0 = time.perf_counter()
store = ResultStore.open(run, check=False)
if mode == "loaded":
    table = store.table()
    store.write_results(table)
    cols = {c: table.column(c).to_numpy(zero_copy_only=False) for c in table.column_names}
else:
    store.write_results()
    cols = ParquetColumns(run / "results.parquet")
summary = summarize(cols, OUTCOME_KEYS)
ok = cols["status"] == "ok"
plot_landing(cols["landing_east_m"][ok], cols["landing_north_m"][ok], summary["landing_ellipses"], run / "landing.png")
plot_apogee_histogram(cols["apogee_m"][ok], run / "apogee.png")
elapsed = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"base_mb": base, "peak_mb": peak, "s": elapsed, "summary": summary}, default=float))
"""


def replicate(source: Path, dest: Path, n: int) -> None:
    """A run folder of ``n`` samples made of ``source``'s part files with new sample indices."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = sorted((source / "parts").glob("part-*.parquet"))
    tables = [pq.read_table(p) for p in parts]
    (dest / "parts").mkdir(parents=True)
    manifest = json.loads((source / "manifest.json").read_text())
    manifest["n"] = n
    (dest / "manifest.json").write_text(json.dumps(manifest))
    done, k = 0, 0
    while done < n:
        t = tables[k % len(tables)]
        rows = min(t.num_rows, n - done)
        t = t.slice(0, rows)
        t = t.set_column(t.column_names.index("sample"), "sample", pa.array(range(done, done + rows), pa.int64()))
        k += 1
        pq.write_table(t, dest / "parts" / f"part-{k:06d}-{done:08d}.parquet")
        done += rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="source", type=Path, required=True, help="a finished Monte Carlo run folder")
    ap.add_argument("--n", type=int, nargs="+", default=[20000])
    args = ap.parse_args()
    print(f"{'samples':>8s} {'mode':>9s} {'peak above imports':>19s} {'time':>8s}")
    for n in args.n:
        results = {}
        for mode in ("loaded", "streamed"):
            with tempfile.TemporaryDirectory() as tmp:
                run = Path(tmp) / "run"
                replicate(args.source, run, n)
                done = subprocess.run([sys.executable, "-c", CHILD, mode, str(run)], capture_output=True, text=True,
                                      cwd=ROOT, check=True)
                results[mode] = json.loads(done.stdout.splitlines()[-1])
                shutil.rmtree(run)
            r = results[mode]
            print(f"{n:8d} {mode:>9s} {r['peak_mb'] - r['base_mb']:15.0f} MB {r['s']:7.2f} s")
        a, b = results["loaded"]["summary"], results["streamed"]["summary"]
        same = json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
        print(f"  same summary: {same}; apogee mean change {b['apogee_m']['mean'] - a['apogee_m']['mean']:+.1e} m, "
              f"landing ellipse centre change "
              f"{b['landing_ellipses'][1]['center_east'] - a['landing_ellipses'][1]['center_east']:+.1e} m E, "
              f"{b['landing_ellipses'][1]['center_north'] - a['landing_ellipses'][1]['center_north']:+.1e} m N")


if __name__ == "__main__":
    main()
