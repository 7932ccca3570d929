"""The repository stands alone: no file points at the scaffolding it was started from.

Users get this repository only. Conventions (state order, frames, units, topics, time) live in
``ros2_ws/src/quad_msgs_py/README.md`` (Conventions); the thesis is cited by its equation,
theorem and section numbers, never by a path outside the repository.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: What only exists outside the repository.
OUTSIDE = re.compile(r"DESIGN\.md|\.\./shared\b|/work/shared|shared/seed")


def tracked_text_files() -> list[Path]:
    """Every file git tracks (or would add: untracked, not ignored), text only."""
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    paths = [ROOT / p for p in listed.decode().split("\0") if p]
    return [p for p in paths if p.is_file() and p.suffix not in {".png", ".mcap", ".db3", ".parquet"}]


def test_no_file_points_outside_the_repository():
    offenders = []
    for path in tracked_text_files():
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        offenders += [f"{path.relative_to(ROOT)}:{n}: {line.strip()}" for n, line in enumerate(text.splitlines(), 1) if OUTSIDE.search(line)]
    offenders = [o for o in offenders if not o.startswith("tests/test_standalone.py")]
    assert not offenders, "\n".join(offenders)


def test_the_conventions_the_docstrings_cite_exist():
    readme = (ROOT / "ros2_ws/src/quad_msgs_py/README.md").read_text(encoding="utf-8")
    assert "## Conventions" in readme and "[phi theta psi p q r x y z vx vy vz]" in readme
