"""What a flight's result depends on, as one content hash (the campaign's resume key).

A flight's row is a pure function of

* its scenario mapping, less ``name`` and ``description`` (labels, not configuration);
* the KPI options (recovery band and hold);
* the code that flies it and judges it: every Python source file of ``quad_sim``,
  ``quad_fdd``, ``quad_control`` and ``quad_msgs_py``, the ``quad_bringup`` modules on a
  flight's path (:data:`FLIGHT_MODULES`), the committed gain files, the versions of Python,
  numpy, scipy and numba, and :data:`ROW_FORMAT`;
* the gain files of a scenario's own ``gains_dir``, when it has one;
* the user's code behind a scenario's ``command_source`` (``controller: external``,
  :func:`quad_bringup.command_source.source_files`): the named module, every source file of
  its top-level package, and what they import outside the standard library, the installed
  packages and :data:`FLIGHT_PACKAGES`: an edit of your controller or of a helper it
  imports flies it again.

:func:`flight_key` hashes the canonical JSON of all of these (sorted keys, no spaces,
floats as Python writes them, which round-trip exactly). A git commit would miss an
uncommitted edit, so the sources themselves are hashed (about 10 ms, once per process);
the commit is recorded in ``summary.json`` for people. A changed gain file, controller or
KPI definition changes every key, so a rerun flies everything again instead of reusing
stale rows; an unrelated change (a plot, the report, this package's engine) does not.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import platform
import subprocess
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any

#: Version of the journal's row layout (:func:`quad_bringup.campaign.flight.fly_checked`); bump it when a row changes.
ROW_FORMAT = 1
#: Packages hashed whole.
FLIGHT_PACKAGES = ("quad_sim", "quad_fdd", "quad_control", "quad_msgs_py")
#: ``quad_bringup`` modules a flight and its KPIs go through.
FLIGHT_MODULES = (
    "quad_bringup.harness",
    "quad_bringup.scenario",
    "quad_bringup.flight_log",
    "quad_bringup.kpi",
    "quad_bringup.report",
    "quad_bringup.campaign.flight",
    "quad_bringup.command_source",
)
_VERSIONED = ("numpy", "scipy", "numba")
_EXCLUDED_KEYS = ("name", "description")


def canonical_json(value: Any) -> str:
    """`value` as canonical JSON (sorted keys, no whitespace; NaN and inf refused)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=True)


def _origin(module: str) -> Path:
    spec = importlib.util.find_spec(module)
    if spec is None or spec.origin is None:
        raise ImportError(f"campaign: cannot locate module {module}")
    return Path(spec.origin)


def _hash_files(digest, files: list[Path], root: Path) -> None:
    for path in sorted(files):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())


def gains_digest(directory: str | Path) -> str:
    """sha256 of the ``*.yaml`` files of a gain directory (names and contents)."""
    root = Path(directory)
    digest = hashlib.sha256()
    _hash_files(digest, list(root.glob("*.yaml")), root)
    return digest.hexdigest()


@cache
def code_digest() -> str:
    """sha256 of the code and data every flight depends on (see the module docstring)."""
    import numba
    import numpy
    import scipy

    from quad_control.gains.catalogue import GAINS_DIR

    digest = hashlib.sha256()
    digest.update(f"row {ROW_FORMAT}; python {platform.python_version()}; ".encode())
    for module in (numpy, scipy, numba):
        digest.update(f"{module.__name__} {module.__version__}; ".encode())
    for package in FLIGHT_PACKAGES:
        root = _origin(package).parent
        _hash_files(digest, [p for p in root.rglob("*.py") if "__pycache__" not in p.parts], root.parent)
    for module in FLIGHT_MODULES:
        path = _origin(module)
        _hash_files(digest, [path], path.parent.parent)
    digest.update(gains_digest(GAINS_DIR).encode())
    return digest.hexdigest()


def _command_source_digest(spec: Any) -> str | None:
    """sha256 of the user's code behind ``spec`` (``module:callable``; module names and file contents); None without one."""
    if not isinstance(spec, str) or ":" not in spec:
        return None
    from quad_bringup.command_source import source_files

    digest = hashlib.sha256()
    for module, path in source_files(spec, covered=FLIGHT_PACKAGES):
        digest.update(module.encode() + b"\0" + hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def flight_key(scenario: Mapping[str, Any], kpi: Mapping[str, float], code: str) -> str:
    """The content hash of one flight (hex sha256, see the module docstring)."""
    config = {k: v for k, v in scenario.items() if k not in _EXCLUDED_KEYS}
    gains_dir = config.get("gains_dir")
    material = {
        "scenario": config,
        "kpi": dict(kpi),
        "code": code,
        "gains": gains_digest(gains_dir) if isinstance(gains_dir, str) and gains_dir else None,
        "command_source": _command_source_digest(config.get("command_source")),
    }
    return hashlib.sha256(canonical_json(material).encode()).hexdigest()


def git_commit(start: Path) -> str | None:
    """``git describe --always --dirty`` of the repository holding `start`, None without git."""
    try:
        out = subprocess.run(
            ["git", "-C", str(start), "describe", "--always", "--dirty", "--abbrev=12"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None
