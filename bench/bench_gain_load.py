"""Gain-file loading: libyaml (``yaml.CSafeLoader``) against PyYAML's pure-Python ``SafeLoader``, in the same run.

Baseline: the pure-Python ``yaml.SafeLoader`` (what ``yaml.safe_load`` uses, and what the
loader used before). For every committed gain file, best of N:

- parse: the YAML text to builtins, with each loader;
- load: the whole ``load_gain_file`` (parse, digest, model rebuild, re-derivation of the
  discrete controllers, certificate re-check) with each loader.

Then a cold start: a fresh interpreter importing the loader and loading
``ch6_ilom_inner``, best of 3, as the loader was before (pure-Python parser, and
``scipy.signal`` imported for ``cont2discrete``, 0.5-1 s) and as it is now. Prints
milliseconds and the ratios baseline / now; the target is < 0.3 s per file.

Run: ``.venv/bin/python bench/bench_gain_load.py [--repeats N]`` (needs the repo venv).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

import yaml

from quad_control.gains import gainfile
from quad_control.gains.catalogue import GAINS_DIR
from quad_sim.params import VehicleParams

LOADERS = {"SafeLoader (baseline)": yaml.SafeLoader, "CSafeLoader": getattr(yaml, "CSafeLoader", None)}
COLD = """
import sys, time
t0 = time.perf_counter()
import yaml
from quad_control.gains import gainfile
from quad_control.gains.catalogue import GAINS_DIR
gainfile._LOADER = getattr(yaml, sys.argv[1])
t1 = time.perf_counter()
if sys.argv[2] == "signal":
    import scipy.signal  # what the first load imported before (cont2discrete)
gainfile.load_gain_file(GAINS_DIR / "ch6_ilom_inner.yaml")
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""
COLD_CASES = (
    ("before: SafeLoader + scipy.signal", "SafeLoader", "signal"),
    ("SafeLoader", "SafeLoader", "-"),
    ("now: CSafeLoader", "CSafeLoader", "-"),
)


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="best of N per file and loader (default 5)")
    args = parser.parse_args()
    if LOADERS["CSafeLoader"] is None:
        sys.exit("bench_gain_load: this PyYAML has no libyaml (yaml.CSafeLoader); nothing to compare")
    params = VehicleParams()
    paths = sorted(GAINS_DIR.glob("*.yaml"))
    gainfile.load_gain_file(paths[0], params)  # imports and first-use costs out of the per-file numbers
    print(f"bench_gain_load: PyYAML {yaml.__version__} (libyaml {yaml.__with_libyaml__}), {len(paths)} gain files, best of {args.repeats}")
    print(f"  {'gain file':40s} {'parse py':>9s} {'parse C':>8s} {'ratio':>6s} {'load py':>8s} {'load C':>7s} {'ratio':>6s}   [ms]")
    totals = {"parse": {}, "load": {}}
    for path in paths:
        text = path.read_text()
        row = {}
        for label, loader in LOADERS.items():
            row[("parse", label)] = best(lambda text=text, loader=loader: yaml.load(text, Loader=loader), args.repeats)  # noqa: S506 - safe loaders
            gainfile._LOADER = loader
            row[("load", label)] = best(lambda path=path: gainfile.load_gain_file(path, params), args.repeats)
        gainfile._LOADER = LOADERS["CSafeLoader"]
        py, c = "SafeLoader (baseline)", "CSafeLoader"
        for kind in ("parse", "load"):
            for label in LOADERS:
                totals[kind][label] = totals[kind].get(label, 0.0) + row[(kind, label)]
        print(
            f"  {path.stem:40s} {1e3 * row[('parse', py)]:9.1f} {1e3 * row[('parse', c)]:8.1f} {row[('parse', py)] / row[('parse', c)]:6.1f}"
            f" {1e3 * row[('load', py)]:8.1f} {1e3 * row[('load', c)]:7.1f} {row[('load', py)] / row[('load', c)]:6.1f}"
        )
    py, c = "SafeLoader (baseline)", "CSafeLoader"
    print(
        f"  {'all files':40s} {1e3 * totals['parse'][py]:9.1f} {1e3 * totals['parse'][c]:8.1f} {totals['parse'][py] / totals['parse'][c]:6.1f}"
        f" {1e3 * totals['load'][py]:8.1f} {1e3 * totals['load'][c]:7.1f} {totals['load'][py] / totals['load'][c]:6.1f}"
    )
    print(f"  per file, mean: load {1e3 * totals['load'][c] / len(paths):.1f} ms with libyaml ({1e3 * totals['load'][py] / len(paths):.1f} ms baseline)")
    cold = {}
    for label, loader, signal in COLD_CASES:
        runs = [subprocess.run([sys.executable, "-c", COLD, loader, signal], capture_output=True, text=True, check=True).stdout.split() for _ in range(3)]
        cold[label] = min(float(r[1]) for r in runs)
        print(f"  cold start, {label:34s} imports {min(float(r[0]) for r in runs):.3f} s, first load (ch6_ilom_inner) {cold[label]:.3f} s")
    before, now = cold[COLD_CASES[0][0]], cold[COLD_CASES[-1][0]]
    worst = max(totals["load"][c] / len(paths), now)
    print(f"  cold first load, before / now: {before / now:.1f}; target < 0.3 s per file: {'MET' if worst < 0.3 else 'NOT MET'} (worst {worst:.3f} s)")


if __name__ == "__main__":
    main()
