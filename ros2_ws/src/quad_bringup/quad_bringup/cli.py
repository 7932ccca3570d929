"""The ``quad`` command-line interface.

``./quad`` at the top of the repository bootstraps the virtual environment and
then runs ``python -m quad_bringup.cli``. This module parses the subcommand
and dispatches to its handler:

``quad run [ARGS...]``
    Fly a scenario; everything after ``run`` is handed to
    :func:`quad_bringup.run.main`.
``quad replay|plot|report|recover [ARGS...]``
    Flight data (:mod:`quad_bringup.replay`, :mod:`quad_bringup.plot`,
    :mod:`quad_bringup.report`, :mod:`quad_bringup.recording`); arguments are
    handed over the same way.
``quad equations [--check]``
    Write ``docs/equations.md``, the thesis equation -> code index
    (:mod:`quad_bringup.equation_index`).
``quad test [PYTEST ARGS...]``
    Run the test suite with pytest, using the repository's ``pytest.ini``.
    Everything after ``test`` is passed on to pytest (e.g. ``-k``, ``-x``).

Bad input (a missing, unreadable or invalid file, a bad option value, an output
directory that cannot be used) ends every command with status 2 and one line on
stderr naming the file and the key (argparse's usage errors: the usage, then that
line), before anything is started. Each command documents its other statuses
(``--help``). An unexpected exception is a bug, not bad input: it ends the command
with :data:`EXIT_INTERNAL` and one line saying so; ``QUADFT_TRACEBACK=1`` shows the
traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import os
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

#: pytest's exit code when it collected no tests.
PYTEST_NO_TESTS_COLLECTED = 5
#: Exit status of bad input: nothing was started.
EXIT_USAGE = 2
#: Exit status of a command that met an unexpected exception (sysexits' EX_SOFTWARE): a bug to report.
EXIT_INTERNAL = 70
#: Set to a non-empty value, an unexpected exception shows its traceback instead of one line.
TRACEBACK_ENV = "QUADFT_TRACEBACK"


def repo_root() -> Path:
    """Return the root of the quadft repository.

    Returns
    -------
    pathlib.Path
        ``$QUADFT_ROOT`` if set (``./quad`` sets it), else the nearest
        directory above this file, or above the current directory, that holds
        both ``pytest.ini`` and ``ros2_ws/``.

    Raises
    ------
    SystemExit
        If no such directory is found.
    """
    env = os.environ.get("QUADFT_ROOT")
    if env:
        return Path(env).resolve()
    for start in (Path(__file__).resolve().parent, Path.cwd().resolve()):
        for candidate in (start, *start.parents):
            if (candidate / "pytest.ini").is_file() and (candidate / "ros2_ws").is_dir():
                return candidate
    raise SystemExit("quad: cannot find the quadft repository root; set QUADFT_ROOT")


def output_dir_problem(path: Path, *, must_be_empty: bool = False) -> str | None:
    """Why `path` cannot be used (or made) as an output directory, or None; nothing is created.

    Parameters
    ----------
    path : pathlib.Path
        The directory a command will write into (created with its parents if missing).
    must_be_empty : bool
        Refuse an existing directory that holds anything (a run directory is never mixed with another).
    """
    try:
        if path.exists():
            if not path.is_dir():
                return f"{path}: exists and is not a directory"
            if must_be_empty and any(path.iterdir()):
                return f"{path}: exists and is not empty; choose another --out"
            if not os.access(path, os.W_OK | os.X_OK):
                return f"{path}: not writable"
            return None
        existing = next(p for p in path.absolute().parents if p.exists())
    except OSError as exc:
        return f"{path}: cannot be used as an output directory: {exc.strerror or exc}"
    if not existing.is_dir():
        return f"{path}: cannot be created: {existing} is not a directory"
    if not os.access(existing, os.W_OK | os.X_OK):
        return f"{path}: cannot be created: {existing} is not writable"
    return None


def _exit_status(code: object) -> int:
    """The exit status a ``SystemExit(code)`` stands for (argparse: 0 after --help, 2 after a usage error)."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


def _guarded(prog: str, command: Callable[[Sequence[str]], int]) -> Callable[[Sequence[str]], int]:
    """`command` ending with a status, never a traceback: see the module docstring."""

    def run(argv: Sequence[str]) -> int:
        try:
            rc = command(argv)
        except SystemExit as exc:
            return _exit_status(exc.code)
        except KeyboardInterrupt:
            return 130
        except Exception as exc:  # noqa: BLE001 - the last resort of the command line, see the module docstring
            if os.environ.get(TRACEBACK_ENV):
                raise
            what = " ".join(str(exc).split())[:300]
            print(
                f"quad {prog}: internal error: {type(exc).__name__}: {what} (a bug, please report it; {TRACEBACK_ENV}=1 shows the traceback)", file=sys.stderr
            )
            return EXIT_INTERNAL
        return 0 if rc is None else int(rc)

    run.__doc__ = command.__doc__
    return run


def _module_main(module: str, prog: str) -> Callable[[Sequence[str]], int]:
    """A subcommand that hands its arguments to ``module.main`` (imported lazily: it pulls in rclpy)."""

    def command(argv: Sequence[str]) -> int:
        try:
            target = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            print(f"quad {prog}: {module} is not available", file=sys.stderr)
            return 1
        rc = target.main(list(argv))
        return 0 if rc is None else int(rc)

    command.__doc__ = f"Run ``{module}.main`` with the arguments after ``{prog}``."
    return _guarded(prog, command)


#: pytest options whose next argument is a value, never a test path.
_PYTEST_VALUE_OPTIONS = frozenset({"-k", "-m", "-p", "-o", "-W", "-c", "--deselect"})


def _absolute_test_paths(argv: Sequence[str]) -> list[str]:
    """Make test paths given relative to the caller's directory absolute.

    pytest runs from the repository root (its ``testpaths`` only apply there),
    so ``quad test test/test_x.py::test_y`` typed in a package directory must
    still find the file.
    """
    out: list[str] = []
    previous = ""
    for arg in argv:
        if not arg.startswith("-") and previous not in _PYTEST_VALUE_OPTIONS:
            path, sep, node = arg.partition("::")
            if path and Path(path).exists():
                arg = str(Path(path).resolve()) + sep + node
        out.append(arg)
        previous = arg
    return out


def _cmd_synth(argv: Sequence[str]) -> int:
    """Run ``quad_control.synthesis.cli.main`` with the arguments after ``synth``."""
    from quad_control.synthesis import cli as synth_cli  # lazy: pulls in cvxpy and python-control

    return int(synth_cli.main(list(argv)) or 0)


def _cmd_test(argv: Sequence[str]) -> int:
    """Run pytest over the repository's test paths and return its exit code.

    pytest's exit code 5 (no tests collected) is turned into a failure: a test
    run that executed nothing must never look green.
    """
    root = repo_root()
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "-c",
        str(root / "pytest.ini"),
        "--rootdir",
        str(root),
        *_absolute_test_paths(argv),
    ]
    rc = subprocess.call(cmd, cwd=root)
    if rc == PYTEST_NO_TESTS_COLLECTED:
        print(
            "quad test: FAILED: pytest collected no tests (looked in ros2_ws/src/*/test and tests/; check the paths and any -k/-m filter)",
            file=sys.stderr,
        )
        return 1
    return rc


#: Subcommands; their arguments bypass argparse: name -> (handler, help).
COMMANDS: dict[str, tuple[Callable[[Sequence[str]], int], str]] = {
    "run": (_module_main("quad_bringup.run", "run"), "fly a scenario and write its bag, plots and report"),
    "replay": (_module_main("quad_bringup.replay", "replay"), "republish a bag with /clock; --through fdd re-runs the detector"),
    "plot": (_module_main("quad_bringup.plot", "plot"), "seed-style figures of one or more bags, overlaid"),
    "report": (_module_main("quad_bringup.report", "report"), "KPI table of one or more bags (markdown and JSON)"),
    "recover": (_module_main("quad_bringup.recording", "recover"), "rebuild a readable bag from one whose recorder was killed"),
    "campaign": (
        _module_main("quad_bringup.campaign.cli", "campaign"),
        "fly a campaign spec on a Dask cluster; campaign report DIR, campaign reflight DIR ROW",
    ),
    "thesis": (_module_main("quad_bringup.thesis", "thesis"), "fly the thesis's scenarios; write docs/fidelity.md and the figure replicas (--check)"),
    "equations": (_module_main("quad_bringup.equation_index", "equations"), "write docs/equations.md, thesis equations and theorems -> code (--check)"),
    "test": (_guarded("test", _cmd_test), "run the test suite with pytest (extra args go to pytest)"),
    "synth": (_guarded("synth", _cmd_synth), "regenerate the gain files from designs.yaml (--only, --check, --list)"),
}


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level argument parser.

    Returns
    -------
    argparse.ArgumentParser
        Parser with one subparser per entry of :data:`COMMANDS`.
    """
    parser = argparse.ArgumentParser(
        prog="quad",
        description="quadft: quadcopter fault-tolerant control suite (ROS 2 Jazzy).",
        epilog=f"Exit status {EXIT_USAGE}: bad input (one line naming the file and key), nothing started; "
        f"{EXIT_INTERNAL}: an unexpected error (a bug). Each command lists its others in its --help.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in ("run", "replay", "plot", "report", "recover", "campaign", "thesis", "equations"):
        passthrough = sub.add_parser(name, help=COMMANDS[name][1], add_help=False, description=f"{COMMANDS[name][1]}; arguments go to quad_bringup.{name}.")
        passthrough.add_argument("args", nargs=argparse.REMAINDER, help=f"arguments for quad {name}")
    synth = sub.add_parser("synth", help=COMMANDS["synth"][1], add_help=False, description="Regenerate gain files; arguments go to quad_control.synthesis.cli.")
    synth.add_argument("args", nargs=argparse.REMAINDER, help="arguments for quad synth")
    test = sub.add_parser(
        "test",
        help=COMMANDS["test"][1],
        description="Run pytest with the repository pytest.ini over ros2_ws/src/*/test "
        "and tests/. Any further arguments (e.g. -k EXPR, -x, a test path) "
        "are passed to pytest unchanged. Exits non-zero if no test is collected.",
    )
    test.add_argument("pytest_args", nargs=argparse.REMAINDER, help="arguments for pytest")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``quad``.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        Process exit code (argparse's help and usage errors included: never raises SystemExit).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        if argv and argv[0] in COMMANDS:
            name, rest = argv[0], argv[1:]
            # `quad test -h` shows our help; every other argument is passed through
            # verbatim (argparse would mangle pytest options such as `-k EXPR`).
            if name == "test" and rest in (["-h"], ["--help"]):
                parser.parse_args(argv)
            return COMMANDS[name][0](rest)
        parser.parse_args(argv)  # prints help / usage error and exits
        parser.error("no command given")  # not reached: a command is required
    except SystemExit as exc:
        return _exit_status(exc.code)
    return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
