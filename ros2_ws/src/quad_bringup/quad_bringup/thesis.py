"""``quad thesis``: fly every thesis scenario, write the figure replicas and the fidelity table.

Flies each scenario of ``scenarios/thesis/`` with the ROS-free harness
(:func:`quad_bringup.harness.fly`, the graph's own cores; ``--jobs`` at a time, in
worker processes), measures every flight claim of the thesis's 6.6.1, 6.6.2 and 7.6
(:mod:`quad_bringup.fidelity`) and writes, under ``--out`` (default the repository's
``docs/``):

``fidelity.json``
    Our value of every claim, what each flight did, the figure replicas written and
    the :func:`fingerprint` of everything they depend on (code, gain files,
    scenarios, claim definitions);
``fidelity.md``
    The table claim | thesis | ours | verdict, rendered from ``fidelity.json``
    (:func:`quad_bringup.fidelity.fidelity_markdown`);
``figures/fig_6_13.png`` ... ``fig_7_18.png``
    Replicas of the thesis's Figs. 6.13-6.24 and 7.10-7.18: the same quantities and
    panels, each with the comparison the thesis draws (healthy-only, no
    re-initialisation, the constant H2 baseline); a figure whose flights are not
    shipped is skipped (7.17-7.18: the output-feedback design is not flown);
``ilom_switched.png``
    The README's figure: the shipped ``default`` scenario (what ``quad run`` flies).

``quad thesis --check`` flies nothing: it exits 1 when ``fidelity.json`` is stale
(its fingerprint is not the current one) or ``fidelity.md`` is not what it renders to.
Exit statuses: 0 written (or current), 1 stale or a flight failed, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing
import sys
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from quad_bringup import fidelity
from quad_bringup.cli import EXIT_USAGE, output_dir_problem, repo_root
from quad_bringup.run import scenarios_dir

THESIS_DIR_NAME = "thesis"
#: Flown for the README's figure only.
README_SCENARIO = "default"
DPI = 100


def thesis_dir() -> Path:
    """Directory of the thesis scenarios."""
    return scenarios_dir() / THESIS_DIR_NAME


def thesis_scenarios() -> dict[str, Path]:
    """Every thesis scenario file by name (its stem), sorted."""
    return {p.stem: p for p in sorted(thesis_dir().glob("*.yaml"))}


def fingerprint(paths: Sequence[Path]) -> str:
    """sha256 of what the results depend on: the flight code and gain files, the scenarios, the claims.

    The code is :func:`quad_bringup.campaign.identity.code_digest` (every source of the
    packages that fly and the committed gain files); then each scenario file and
    :mod:`quad_bringup.fidelity` (the measures).
    """
    from quad_bringup.campaign.identity import code_digest

    digest = hashlib.sha256(code_digest().encode())
    for path in sorted(paths, key=lambda p: p.name):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    digest.update(Path(fidelity.__file__).read_bytes())
    return digest.hexdigest()


def _effectiveness(scenario, motor: int = 3) -> tuple[tuple[float, float], ...]:
    for fault in scenario.resolved()["faults"]:
        if fault["motor"] == motor and "effectiveness" in fault:
            return tuple((float(t), float(k)) for t, k in fault["effectiveness"])
    return ()


def fly_one(path: str) -> tuple[str, fidelity.Flight | None, dict, str]:
    """Worker: fly the scenario file `path`; (name, flight or None, info, error)."""
    from quad_bringup.harness import fly
    from quad_bringup.kpi import flight_kpis
    from quad_bringup.scenario import load_scenario

    name = Path(path).stem
    t0 = time.perf_counter()
    try:
        scenario = load_scenario(path)
        log = fly(scenario).log
        flight = fidelity.Flight(log, flight_kpis(log), _effectiveness(scenario))
    except Exception as exc:  # noqa: BLE001 - a flight that cannot fly is reported, the others still are
        return name, None, {"description": "", "error": " ".join(str(exc).split())[:400]}, f"{type(exc).__name__}: {exc}"
    info = {
        "description": scenario.description,
        "outcome": flight.kpis.outcome,
        "duration_s": float(log.t[-1]),
        "lost_at_s": flight.lost_at,
        "wall_s": round(time.perf_counter() - t0, 1),
    }
    return name, flight, info, ""


def fly_all(paths: Mapping[str, Path], jobs: int, progress=print) -> tuple[dict[str, fidelity.Flight], dict[str, dict], list[str]]:
    """Fly `paths` (name -> file), `jobs` at a time; (flights, info per scenario, errors)."""
    flights, infos, errors = {}, {}, []

    def take(result) -> None:
        name, flight, info, error = result
        infos[name] = info
        if flight is None:
            errors.append(f"{name}: {error}")
            progress(f"  {name}: FAILED: {error}")
            return
        flights[name] = flight
        lost = f", lost at {info['lost_at_s']:.2f} s" if info["lost_at_s"] is not None else ""
        progress(f"  {name}: {info['outcome']}{lost} ({info['wall_s']} s)")

    if jobs <= 1:
        for path in paths.values():
            take(fly_one(str(path)))
    else:
        # spawn: each worker imports numba's kernels afresh (fork after BLAS threads can deadlock)
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            for result in pool.map(fly_one, [str(p) for p in paths.values()]):
                take(result)
    return flights, {name: infos[name] for name in paths if name in infos}, errors


# --- figures ------------------------------------------------------------------------------------


def _lines(flights: Mapping[str, fidelity.Flight], quantity: str, runs: Sequence[tuple[str, str]], reference: bool = True) -> list:
    """Series of `quantity` for each (scenario, label) of `runs` that was flown; the common reference once."""
    from quad_bringup.figures import series

    out = []
    for k, (name, label) in enumerate(runs):
        if name in flights:
            out += series(flights[name].log, quantity, label, reference=reference and k == 0)
    return out


def _loe_series(flight: fidelity.Flight, label: str):
    from quad_bringup.figures import Series

    knots = flight.effectiveness
    t = np.array([k[0] for k in knots] + [float(flight.log.t[-1])])
    loe = np.array([1.0 - k[1] for k in knots] + [1.0 - knots[-1][1]])
    return Series(label, t, loe)


def replica_specs(flights: Mapping[str, fidelity.Flight]) -> dict[str, tuple]:
    """File stem -> (title, panels, options) of every figure replica that can be drawn from `flights`."""
    f = flights
    iloc = [(fidelity.ILOC, "switched recovery"), (fidelity.ILOC_HEALTHY, "healthy-mode controller")]
    ilom_ab = [(fidelity.ILOM_NONE, "without (6.61)"), (fidelity.ILOM, "with (6.61)")]
    ch7 = [(fidelity.CONSTANT, "constant H2"), (fidelity.H2, "switched H2"), (fidelity.HINF, "switched H-inf")]
    relaxed = [(fidelity.H2_RELAXED, "switched H2, relaxed"), (fidelity.HINF_RELAXED, "switched H-inf, relaxed")]
    forces = ("f1", "f2", "f3", "f4")
    specs: dict[str, tuple] = {}

    def add(stem: str, title: str, panels: list, **options) -> None:
        if all(any(len(s.t) for s in lines) for _, lines in panels):
            specs[stem] = (title, panels, options)

    add(
        "fig_6_13",
        "Fig. 6.13: LOC profile of motor 3 (1 fault-free, 2 loss of control) and the controller index, T_D = 0.5 s",
        [("index", _lines(f, "index", [(fidelity.ILOC, "ideal FDD"), (fidelity.ILOC_FDD, "residual detector")]))],
    )
    add("fig_6_14", "Fig. 6.14: heave velocity tracking, intermittent LOC of motor 3", [("vz", _lines(f, "vz", iloc))])
    add("fig_6_15", "Fig. 6.15: x-velocity while tracking the heave demand, LOC of motor 3", [("vx", _lines(f, "vx", iloc))])
    add("fig_6_16", "Fig. 6.16: y-velocity while tracking the heave demand, LOC of motor 3", [("vy", _lines(f, "vy", iloc))])
    add("fig_6_17", "Fig. 6.17: Euler angles corresponding to Fig. 6.14", [(q, _lines(f, q, iloc)) for q in ("phi", "theta", "psi")])
    add("fig_6_18", "Fig. 6.18: rotor forces of the switched controller under LOC", [(q, _lines(f, q, iloc[:1])) for q in forces])
    for stem, q, what in (("fig_6_19", "vz", "heave velocity"), ("fig_6_20", "vx", "x-velocity"), ("fig_6_21", "vy", "y-velocity")):
        add(
            stem,
            f"Fig. {stem[4]}.{stem[6:]}: {what}, intermittent loss of motor 3 (a) without, (b) with the re-initialisation (6.61)",
            [(q, _lines(f, q, [run])) for run in ilom_ab],
            columns=["(a) without (6.61)", "(b) with (6.61)"],
        )
    add(
        "fig_6_22",
        "Fig. 6.22: intermittent loss of motor 3 (1 fault-free, 2 lost) and the controller index; zooms on the first loss and return",
        [("index", _lines(f, "index", [(fidelity.ILOM, "with (6.61)")]))] * 3,
        columns=["whole flight", "loss at 20 s", "return at 39 s"],
        zooms=[None, (19.9, 20.3), (38.9, 39.4)],
    )
    add("fig_6_23", "Fig. 6.23: roll, pitch and yaw rate, switched recovery with (6.61)", [(q, _lines(f, q, ilom_ab[1:])) for q in ("phi", "theta", "r")])
    add("fig_6_24", "Fig. 6.24: rotor forces of the switched controller with (6.61)", [(q, _lines(f, q, ilom_ab[1:])) for q in forces])
    if fidelity.HINF in f and f[fidelity.HINF].effectiveness:
        add("fig_7_10", "Fig. 7.10: loss of effectiveness of motor 3 (1 - k_3)", [("loe", [_loe_series(f[fidelity.HINF], "LOE of motor 3")])])
    add(
        "fig_7_11",
        "Fig. 7.11: velocities under the time-varying LOE of motor 3: constant H2, switched H2 and switched H-inf",
        [(q, _lines(f, q, ch7)) for q in ("vz", "vx", "vy")],
    )
    add("fig_7_12", "Fig. 7.12: switched H-inf state feedback control output", [(q, _lines(f, q, [(fidelity.HINF, "switched H-inf")])) for q in forces])
    add("fig_7_13", "Fig. 7.13: switched H2 state feedback control output", [(q, _lines(f, q, [(fidelity.H2, "switched H2")])) for q in forces])
    add(
        "fig_7_14",
        "Fig. 7.14: velocities under the LOE, relaxed min-switching: switched H2 and H-inf",
        [(q, _lines(f, q, relaxed)) for q in ("vz", "vx", "vy")],
    )
    add("fig_7_15", "Fig. 7.15: switched H-inf state feedback control output, relaxed min-switching", [(q, _lines(f, q, relaxed[1:])) for q in forces])
    add("fig_7_16", "Fig. 7.16: switched H2 state feedback control output, relaxed min-switching", [(q, _lines(f, q, relaxed[:1])) for q in forces])
    add(
        "fig_7_17",
        "Fig. 7.17: velocities under the LOE, switched H-inf dynamic output feedback",
        [(q, _lines(f, q, [(fidelity.OUTPUT, "output feedback")])) for q in ("vz", "vx", "vy")],
    )
    add(
        "fig_7_18",
        "Fig. 7.18: switched dynamic output feedback H-inf control outputs",
        [(q, _lines(f, q, [(fidelity.OUTPUT, "output feedback")])) for q in forces],
    )
    return specs


def write_figures(flights: Mapping[str, fidelity.Flight], out_dir: Path) -> list[Path]:
    """Every replica of :func:`replica_specs` as ``out_dir/<stem>.png``; returns the paths."""
    from quad_bringup.figures import replica

    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for stem, (title, panels, options) in replica_specs(flights).items():
        zooms = options.pop("zooms", None)
        fig = replica(panels, title, **options)
        if zooms:
            for ax, zoom in zip(fig.axes, zooms):
                if zoom is not None:
                    ax.set_xlim(*zoom)
        path = out_dir / f"{stem}.png"
        fig.savefig(path, dpi=DPI)
        written.append(path)
    return written


def write_readme_figure(path: Path) -> Path:
    """The README's figure: the shipped default scenario through the harness (:func:`~quad_bringup.flight_report.plot_flight`)."""
    from quad_bringup.flight_report import plot_flight
    from quad_bringup.harness import fly
    from quad_bringup.run import resolve_scenario
    from quad_bringup.scenario import load_scenario

    scenario = load_scenario(resolve_scenario(README_SCENARIO))
    log = fly(scenario).log  # (no loss of effectiveness: plot_flight needs no bag for its profile)
    plot_flight(log, path, f"{scenario.name}: {scenario.description}")
    return path


# --- results --------------------------------------------------------------------------------------


def results_document(values: Mapping[str, float | None], infos: Mapping[str, dict], print_: str, figures: Sequence[str]) -> dict:
    """The ``fidelity.json`` document; `figures`: the stems of the replicas written beside it."""
    return {"format": "quadft-fidelity/1", "fingerprint": print_, "flights": dict(infos), "values": dict(values), "figures": sorted(figures)}


def render(document: Mapping) -> str:
    """``fidelity.md`` of a ``fidelity.json`` document."""
    header = (
        "Generated by `quad thesis` from the flights of `ros2_ws/src/quad_bringup/scenarios/thesis/` (ROS-free harness, "
        "the graph's own cores) and the claim definitions of `quad_bringup/fidelity.py`; figure replicas in "
        "[`figures/`](figures/). *reproduced*: ours meets the target; *beaten*: better than the thesis's number in the "
        "claim's favourable direction; *not reached*: neither (where we know why, the last column says it; *n/a*: not "
        "measurable, e.g. a flight that could not be flown or an event never decided). Velocities in m/s, angles "
        "in degrees, times in s."
    )
    return fidelity.fidelity_markdown(document["values"], document["flights"], fidelity.READINGS, header)


def stale(out: Path) -> list[str]:
    """Why the results under `out` are not current (empty if they are)."""
    problems = []
    try:
        document = json.loads((out / "fidelity.json").read_text())
    except (OSError, ValueError) as exc:
        return [f"{out / 'fidelity.json'}: unreadable ({exc})"]
    current = fingerprint(list(thesis_scenarios().values()))
    if document.get("fingerprint") != current:
        problems.append(f"{out / 'fidelity.json'}: flown with other code, gain files, scenarios or claim definitions (run `./quad thesis`)")
    try:
        if (out / "fidelity.md").read_text() != render(document):
            problems.append(f"{out / 'fidelity.md'}: not what fidelity.json renders to (run `./quad thesis`)")
    except OSError as exc:
        problems.append(f"{out / 'fidelity.md'}: unreadable ({exc})")
    return problems


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``quad thesis`` (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="quad thesis", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="output directory (default: the repository's docs/)")
    parser.add_argument("--jobs", type=int, default=2, help="flights flown at a time (default 2)")
    parser.add_argument("--check", action="store_true", help="fly nothing; exit 1 if fidelity.json / fidelity.md are not current")
    parser.add_argument("--no-figures", action="store_true", help="write the table only")
    args = parser.parse_args(argv)
    out = args.out if args.out is not None else repo_root() / "docs"
    if args.jobs < 1:
        parser.error(f"--jobs {args.jobs}: expected >= 1")
    if args.check:
        problems = stale(out)
        for p in problems:
            print(f"quad thesis --check: {p}", file=sys.stderr)
        if not problems:
            print(f"quad thesis --check: {out / 'fidelity.md'} is current")
        return 1 if problems else 0
    problem = output_dir_problem(out)
    if problem:
        print(f"quad thesis: --out {problem}", file=sys.stderr)
        return EXIT_USAGE
    paths = thesis_scenarios()
    progress = lambda text: print(text, file=sys.stderr, flush=True)  # noqa: E731
    progress(f"quad thesis: flying {len(paths)} scenarios of {thesis_dir()}, {args.jobs} at a time")
    t0 = time.perf_counter()
    flights, infos, errors = fly_all(paths, args.jobs, progress)
    values = fidelity.measure_all(flights)
    out.mkdir(parents=True, exist_ok=True)
    figures = []
    if not args.no_figures:
        for path in write_figures(flights, out / "figures"):
            figures.append(path.stem)
            print(path)
        print(write_readme_figure(out / "ilom_switched.png"))
    document = results_document(values, infos, fingerprint(list(paths.values())), figures)
    (out / "fidelity.json").write_text(json.dumps(document, indent=1, sort_keys=False, allow_nan=False) + "\n")
    (out / "fidelity.md").write_text(render(document))
    print(out / "fidelity.md")
    judged = fidelity.verdicts(values)
    counts = {v: sum(1 for k in judged.values() if k is v) for v in fidelity.Verdict}
    progress(f"quad thesis: {', '.join(f'{n} {v.value}' for v, n in counts.items())} of {len(judged)} claims in {time.perf_counter() - t0:.0f} s")
    for e in errors:
        print(f"quad thesis: flight failed: {e}", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
