"""Isolation of ROS graphs: a private ROS_DOMAIN_ID per graph and localhost-only discovery.

Domain ids are leased through ``flock`` on files in a shared directory, so
concurrent test runs and launches on one machine never share a domain. A lease
ends when its holder closes it or its process exits (the kernel drops the lock).
"""

from __future__ import annotations

import fcntl
import itertools
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

# Fast DDS maps domain d to UDP ports 7400 + 250 d + ...; 1..100 stays clear of
# the default domain 0 and below the ephemeral port range.
DOMAIN_RANGE = range(1, 101)
LEASE_DIR = Path(tempfile.gettempdir()) / "quadft-domain-leases"
_LEASES = itertools.count()  # leases taken by this process
ISOLATION_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp"}


@dataclass
class DomainLease:
    """A leased ROS domain id; release it (or use as a context manager) when the graph is gone."""

    domain_id: int
    _fd: int

    def release(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> DomainLease:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def lease_domain_id() -> DomainLease:
    """Lease a free domain id from :data:`DOMAIN_RANGE`.

    Raises
    ------
    RuntimeError
        Every id is leased by other graphs on this machine.
    """
    LEASE_DIR.mkdir(parents=True, exist_ok=True)
    # Spread concurrent callers over the range, and move on at each lease: a domain just
    # released may still hold a killed graph's Fast DDS shared-memory ports, and a test
    # graph reusing it at once was seen to match endpoints that then exchanged nothing.
    start = (os.getpid() + next(_LEASES)) % len(DOMAIN_RANGE)
    ids = list(DOMAIN_RANGE)
    for domain_id in ids[start:] + ids[:start]:
        fd = os.open(LEASE_DIR / f"{domain_id}.lock", os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        return DomainLease(domain_id, fd)
    raise RuntimeError(f"no free ROS domain id in {DOMAIN_RANGE.start}..{DOMAIN_RANGE.stop - 1} (leases in {LEASE_DIR})")


def isolated_environment(domain_id: int, base: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for a child process of the graph on `domain_id`, localhost-only discovery."""
    env = dict(os.environ if base is None else base)
    env.update(ISOLATION_ENV)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy in favour of the range variable
    return env
