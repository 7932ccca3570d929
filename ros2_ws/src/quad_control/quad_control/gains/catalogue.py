"""Gain designs by name: the gain-file directory, name resolution, and the per-motor sets.

A design is always given by name, never by path: :func:`resolve_design` accepts a plain
name (:data:`DESIGN_NAME`, ``[a-z0-9_]+``) and finds ``<gains_dir>/<name>.yaml``, refusing
anything else (``../x``, ``/abs/x``, ``x.yaml``, a file outside the directory through a
link) with one :class:`~quad_control.gains.gainfile.GainFileError` line naming the
key and the value.

Per-motor designs
    Every chapter-6 inner design and every chapter-7 design exists for a fault of each
    motor 1..4. ``<design>`` (e.g. ``ch6_ilom_inner``) is the synthesised one, for the
    motor of its ``designs.yaml`` settings (motor 3, the seed's case, in the committed
    set); ``<design>_m<k>`` is the design for motor k (``ch6_ilom_inner_m1``, ``_m2``,
    ``_m4``), the image of ``<design>`` under an exact symmetry of the vehicle
    (:mod:`quad_control.synthesis.symmetry`; for chapter 6 the faulty controller is the
    image and the healthy one is shared, so all four fly the same healthy controller), or
    synthesised for motor k where no symmetry is exact. Each is a complete gain file,
    sealed and re-certified on load against its own motor's model. :func:`design_for_motor` names the file of a motor,
    :func:`load_design` loads one, :func:`designs_by_motor` all four.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType

from quad_control.gains.design import Design
from quad_control.gains.gainfile import GainFileError, load_gain_file
from quad_msgs_py.package_data import package_share
from quad_sim.params import VehicleParams

#: The package's data root: ``ros2_ws/src/quad_control`` when running from the source tree (the
#: editable venv of ``./quad``), else ``<prefix>/share/quad_control`` from the ament index (a
#: ``colcon build`` install space); see :func:`quad_msgs_py.package_data.package_share`.
PACKAGE_DIR = package_share("quad_control", Path(__file__).resolve().parents[2])
#: The committed gain files, ``<PACKAGE_DIR>/gains`` (the default of every loader and of ``quad synth``).
GAINS_DIR = PACKAGE_DIR / "gains"
#: What a design name may be: lower-case letters, digits and '_' (at most 64), so never a path.
DESIGN_NAME = re.compile(r"^[a-z0-9_]{1,64}$")
MOTORS = (1, 2, 3, 4)


def resolve_design(name: str, gains_dir: str | Path = GAINS_DIR, *, key: str = "design") -> Path:
    """The gain file of design `name` in `gains_dir`.

    Parameters
    ----------
    name : str
        A design name (:data:`DESIGN_NAME`), e.g. ``"ch6_ilom_inner"`` or ``"ch6_ilom_inner_m1"``.
    gains_dir : path-like
        Directory of the gain files (default :data:`GAINS_DIR`).
    key : str
        The setting `name` came from (a scenario key, a ROS parameter), named in errors.

    Returns
    -------
    pathlib.Path
        ``<gains_dir>/<name>.yaml``, an existing file inside `gains_dir`.

    Raises
    ------
    GainFileError
        `name` is not a plain design name, or there is no such gain file in `gains_dir`.
    """
    if not isinstance(name, str) or not DESIGN_NAME.fullmatch(name):
        raise GainFileError(f"key '{key}' = {name!r}: expected a design name (lower-case letters, digits and '_', e.g. 'ch6_ilom_inner'), not a path")
    directory = Path(gains_dir)
    if not directory.is_dir():
        raise GainFileError(f"key '{key}' = {name!r}: the gain directory {directory} does not exist")
    path = directory / f"{name}.yaml"
    if not path.is_file():
        raise GainFileError(f"key '{key}' = {name!r}: no gain file {path}")
    if path.resolve().parent != directory.resolve():
        raise GainFileError(f"key '{key}' = {name!r}: {path} leads outside {directory} ({path.resolve()})")
    return path


def design_for_motor(name: str, motor: int, gains_dir: str | Path = GAINS_DIR) -> str:
    """The name of design `name`'s gain file for a fault of `motor` (1..4).

    ``<name>_m<motor>`` when that file exists in `gains_dir`, else `name` itself (the
    synthesised design, whose own motor :func:`load_design` then checks).
    """
    if motor not in MOTORS:
        raise GainFileError(f"motor = {motor!r}: expected one of {list(MOTORS)}")
    resolve_design(name, gains_dir)
    variant = f"{name}_m{motor}"
    return variant if (Path(gains_dir) / f"{variant}.yaml").is_file() else name


def load_design(name: str, params: VehicleParams | None, *, gains_dir: str | Path = GAINS_DIR, motor: int | None = None, key: str = "design") -> Design:
    """Load and re-certify design `name` from `gains_dir` (:func:`~quad_control.gains.gainfile.load_gain_file`).

    Parameters
    ----------
    name : str
        Design name (never a path).
    params : VehicleParams or None
        The vehicle the file must be designed for (None: any).
    gains_dir : path-like
    motor : int, optional
        Load the design for a fault of this motor (1..4) instead: ``<name>_m<motor>`` or
        `name` itself, whichever is designed for that motor.
    key : str
        Where `name` came from, for errors.

    Raises
    ------
    GainFileError
        Bad name, no such file, a file that fails its checks, or no design for `motor`.
    """
    if motor is None:
        return load_gain_file(resolve_design(name, gains_dir, key=key), params)
    resolve_design(name, gains_dir, key=key)
    file_name = design_for_motor(name, motor, gains_dir)
    design = load_gain_file(resolve_design(file_name, gains_dir, key=key), params)
    designed_for = design.model_args.get("faulty_motor")
    if designed_for != motor:
        raise GainFileError(
            f"key '{key}' = {name!r}: no design for motor {motor} in {gains_dir} "
            f"(no {name}_m{motor}.yaml, and {name}.yaml is for faulty_motor = {designed_for!r})"
        )
    return design


def designs_by_motor(name: str, params: VehicleParams | None, *, gains_dir: str | Path = GAINS_DIR, key: str = "design") -> Mapping[int, Design]:
    """Design `name` for a fault of each motor: ``{1: Design, 2: ..., 3: ..., 4: ...}`` (read-only).

    Each is loaded and re-certified (:func:`load_design` with ``motor=k``); all must share
    the model, the modes and the kind of ``<name>``.

    Raises
    ------
    GainFileError
        A motor's file is missing or fails its checks, or the four differ in model, modes or kind.
    """
    designs = {k: load_design(name, params, gains_dir=gains_dir, motor=k, key=key) for k in MOTORS}
    reference = designs[MOTORS[0]]
    for k, design in designs.items():
        if (design.model, design.modes, design.kind) != (reference.model, reference.modes, reference.kind):
            raise GainFileError(
                f"key '{key}' = {name!r}: {design.name} (motor {k}) is a {design.kind.value} design on {design.model} {list(design.modes)}, "
                f"{reference.name} a {reference.kind.value} on {reference.model} {list(reference.modes)}"
            )
    return MappingProxyType(designs)
