"""Shared helpers of the bad-input corpus (``test_bad_*.py``): run a ``quad`` command in this process
and check that it refused its input the documented way.

A refusal is: the documented exit status (2 for bad input), stderr exactly one line naming
the file and the key (for argparse's usage errors: the usage, then that one line), and no
traceback anywhere in the output.
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from quad_bringup import cli


@dataclass(frozen=True)
class Outcome:
    """What a ``quad`` command did: its exit status and what it printed."""

    status: int
    out: str
    err: str


@pytest.fixture
def quad(capfd):
    """``quad(*argv)``: run ``quad ARGV`` through :func:`quad_bringup.cli.main` here, output captured at the fd level
    (rclpy and rcl write to the file descriptors, not to ``sys.stderr``)."""

    def run(*argv) -> Outcome:
        capfd.readouterr()
        status = cli.main([str(a) for a in argv])
        out, err = capfd.readouterr()
        return Outcome(status, out, err)

    return run


def error_line(outcome: Outcome, *, usage: bool = False) -> str:
    """The one error line of a refusal (after the usage block when `usage`); fails on anything else."""
    assert "Traceback" not in outcome.err and "Traceback" not in outcome.out, outcome.err
    lines = outcome.err.strip("\n").splitlines()
    assert lines, "nothing on stderr"
    if usage:
        assert lines[0].startswith("usage: "), outcome.err
        # argparse wraps a long usage onto indented continuation lines; the error is the last line.
        assert all(line.startswith(" ") for line in lines[1:-1]), outcome.err
        assert not lines[-1].startswith(" "), outcome.err
    else:
        assert len(lines) == 1, outcome.err
    return lines[-1]


@pytest.fixture
def refused(quad):
    """``refused(argv, *names, status=2, usage=False)``: run ``quad ARGV`` and check it refused its input:
    `status`, one error line holding every one of `names` (the file, the key), no traceback. Returns the line."""

    def check(argv, *names, status: int = cli.EXIT_USAGE, usage: bool = False) -> str:
        outcome = quad(*argv)
        line = error_line(outcome, usage=usage)
        for name in names:
            assert str(name) in line, f"{name!r} not in {line!r}"
        assert outcome.status == status, (outcome.status, line)
        return line

    return check
