"""Where a quadft package's data files are: its source tree, or its share directory in the ament index.

Gain files, ``designs.yaml``, scenarios and campaign specs are data files of their
packages (``setup.py`` ``data_files``), installed by ``colcon build`` to
``<prefix>/share/<package>/`` and found there through the ament index
(``AMENT_PREFIX_PATH``). The editable install of ``./quad`` (and ``colcon build
--symlink-install``) runs the modules from the source tree, where the same files lie
in the package's source directory beside ``package.xml``; the editable install
registers nothing in the ament index.

:func:`package_share` takes the copy that belongs to the running code: the source
directory when the module runs from its source tree (so ``quad synth`` rewrites the
committed gain files, never those of some install space on ``AMENT_PREFIX_PATH``), else
the share directory the ament index names.
"""

from __future__ import annotations

import os
import re
from pathlib import Path


class PackageDataError(FileNotFoundError):
    """A package's data directory is neither in its source tree nor in the ament index (names both places looked at)."""


def _is_source_package(directory: Path, package: str) -> bool:
    """True if `directory` is the source directory of `package`: a ``package.xml`` there names it."""
    manifest = directory / "package.xml"
    try:
        text = manifest.read_text(encoding="utf-8")
    except OSError:
        return False
    return re.search(rf"<name>\s*{re.escape(package)}\s*</name>", text) is not None


def package_share(package: str, source_dir: str | Path) -> Path:
    """The data root of `package`: `source_dir` in a source tree, else ``<prefix>/share/<package>``.

    Parameters
    ----------
    package : str
        ROS package name, e.g. ``"quad_control"``.
    source_dir : path-like
        Where the package's source directory would be relative to the calling module
        (e.g. ``Path(__file__).resolve().parents[2]`` for ``quad_control/synthesis/x.py``);
        it is the data root if a ``package.xml`` naming `package` is there.

    Returns
    -------
    pathlib.Path
        An existing directory holding the package's data files (``gains/``,
        ``scenarios/``, ...), laid out as in the source package.

    Raises
    ------
    PackageDataError
        Not a source tree, and `package` is not in the ament index (or
        ``AMENT_PREFIX_PATH`` is unset, or its share directory is missing).
    """
    source = Path(source_dir)
    if _is_source_package(source, package):
        return source
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    prefixes = os.environ.get("AMENT_PREFIX_PATH", "")
    where = (
        f"{package}: no data files: {source} is not its source directory (no package.xml naming it), "
        f"and the ament index (AMENT_PREFIX_PATH={prefixes or '<unset>'})"
    )
    if not prefixes:
        raise PackageDataError(f"{where} cannot be searched; source the install space's setup script, or use ./quad")
    try:
        share = Path(get_package_share_directory(package, print_warning=False))
    except PackageNotFoundError:
        raise PackageDataError(f"{where} does not list {package}; was it installed (colcon build)?") from None
    if not share.is_dir():
        raise PackageDataError(f"{where} names {share}, which does not exist")
    return share
