"""Make ``quad_sim`` and ``quad_msgs_py`` importable for the benchmarks.

In the repo venv (``.venv``, built by ``./quad``) both are installed and import
normally. With any other interpreter that has the dependencies (rclpy, numpy,
scipy, pyyaml), the two source directories are appended to ``sys.path``.
"""

from __future__ import annotations

import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SRC_DIRS = (REPO / "ros2_ws" / "src" / "quad_sim", REPO / "ros2_ws" / "src" / "quad_msgs_py")


def ensure_importable() -> str:
    """Import-check the two packages; fall back to the source tree. Returns where they came from."""
    try:
        import quad_msgs_py  # noqa: F401
        import quad_sim  # noqa: F401

        return "installed"
    except ImportError:
        pass
    for d in SRC_DIRS:
        if str(d) not in sys.path:
            sys.path.append(str(d))
    for name in [m for m in sys.modules if m.split(".")[0] in ("quad_sim", "quad_msgs_py")]:
        del sys.modules[name]  # a half-imported package from the failed attempt
    import quad_msgs_py  # noqa: F401
    import quad_sim  # noqa: F401

    return "source tree (sys.path fallback)"
