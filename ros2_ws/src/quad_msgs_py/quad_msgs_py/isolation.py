"""Isolation of ROS graphs: a private ROS_DOMAIN_ID per graph, DDS bound to the loopback interface.

Domain ids are leased through ``flock`` on files in a shared directory, so
concurrent test runs and launches on one machine never share a domain. A lease
ends when its holder closes it or its process exits (the kernel drops the lock).

The transport is the Fast DDS profile :data:`PROFILE_FILE` (shared memory and
UDPv4 on 127.0.0.1 only, unicast discovery, a 4 s participant lease), given to a
process by the variables of :data:`ISOLATION_ENV` with those of
:data:`ISOLATION_UNSET` removed. Fast DDS reads the profile once per process, when
its first participant is created (the first node of a context), so the variables
must be in place before that; :func:`loopback_violations` lists what a process has
bound anywhere else. See ``docs/security.md`` for what this does and does not protect.
"""

from __future__ import annotations

import fcntl
import ipaddress
import itertools
import os
import tempfile
from collections.abc import MutableMapping
from dataclasses import dataclass
from pathlib import Path

# Fast DDS maps domain d to UDP ports 7400 + 250 d + ...; 1..100 stays clear of
# the default domain 0 and below the ephemeral port range.
DOMAIN_RANGE = range(1, 101)
LEASE_DIR = Path(tempfile.gettempdir()) / "quadft-domain-leases"
_LEASES = itertools.count()  # leases taken by this process
PROFILE_FILE = Path(__file__).with_name("fastdds_loopback.xml")
ISOLATION_ENV = {
    "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
    # SYSTEM_DEFAULT: the participant is the profile's. With LOCALHOST rmw_fastrtps 8.4 adds a UDPv4
    # transport of its own, without interface allow list, bound to 0.0.0.0 and every interface.
    "ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT",
    "FASTRTPS_DEFAULT_PROFILES_FILE": str(PROFILE_FILE),  # the Fast DDS 2.x name (3.x: FASTDDS_...)
    "SKIP_DEFAULT_XML_FILE": "1",  # else ./DEFAULT_FASTRTPS_PROFILES.xml, if any, loads after ours
}
#: Variables that would undo the profile: ROS_LOCALHOST_ONLY=1 forces rmw's LOCALHOST setting (deprecated
#: in Jazzy but honoured); ROS_DISCOVERY_SERVER / ROS_SUPER_CLIENT (or a FASTDDS_ENVIRONMENT_FILE setting
#: them) turn the participant into a discovery-server client with transports of its own;
#: RMW_FASTRTPS_USE_QOS_FROM_XML=1 would take the topics' QoS from XML instead of the contract.
ISOLATION_UNSET = (
    "ROS_LOCALHOST_ONLY",
    "ROS_DISCOVERY_SERVER",
    "ROS_SUPER_CLIENT",
    "FASTDDS_ENVIRONMENT_FILE",
    "RMW_FASTRTPS_USE_QOS_FROM_XML",
)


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

    def __exit__(self, *exc: object) -> None:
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


def isolate(env: MutableMapping[str, str]) -> None:
    """Put the loopback-only transport settings into `env` (``os.environ`` for this process's next participants)."""
    env.update(ISOLATION_ENV)
    for name in ISOLATION_UNSET:
        env.pop(name, None)


def isolated_environment(domain_id: int, base: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for a child process of the graph on `domain_id`: `base` (default ``os.environ``) through :func:`isolate`."""
    env = dict(os.environ if base is None else base)
    isolate(env)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    return env


@dataclass(frozen=True)
class BoundSocket:
    """An IP socket a process holds: protocol (``udp``, ``udp6``, ``tcp``, ``tcp6``), local address and port."""

    protocol: str
    address: str
    port: int

    @property
    def loopback(self) -> bool:
        """True when bound to a loopback address (127.0.0.0/8, ::1, or IPv4-mapped 127.x)."""
        ip = ipaddress.ip_address(self.address)
        mapped = getattr(ip, "ipv4_mapped", None)
        return (mapped or ip).is_loopback


def bound_sockets(pid: int) -> tuple[BoundSocket, ...]:
    """The IP sockets process `pid` holds (Linux: its ``/proc/<pid>/fd`` matched in ``/proc/<pid>/net``).

    Raises
    ------
    OSError
        The process is gone or not ours to inspect.
    """
    inodes = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    for fd in fd_dir.iterdir():
        try:
            target = os.readlink(fd)
        except OSError:  # closed meanwhile
            continue
        if target.startswith("socket:["):
            inodes.add(int(target[len("socket:[") : -1]))
    found = []
    for protocol in ("udp", "udp6", "tcp", "tcp6"):
        with open(f"/proc/{pid}/net/{protocol}") as table:
            next(table)  # header
            for line in table:
                fields = line.split()  # sl local_address rem_address st ... uid timeout inode
                if int(fields[9]) in inodes:
                    found.append(BoundSocket(protocol, *_proc_net_address(fields[1], protocol.endswith("6"))))
    return tuple(sorted(found, key=lambda s: (s.protocol, s.address, s.port)))


def loopback_violations(pid: int) -> tuple[BoundSocket, ...]:
    """The sockets of process `pid` bound to anything but loopback (0.0.0.0 and :: included); empty when isolated."""
    return tuple(s for s in bound_sockets(pid) if not s.loopback)


def _proc_net_address(field: str, v6: bool) -> tuple[str, int]:
    """``/proc/net/{udp,tcp}[6]`` ``ADDR:PORT`` (hex, address in host byte order per 32-bit word) as text and int."""
    address, port = field.split(":")
    raw = bytes.fromhex(address)
    words = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))  # each 32-bit word is little-endian
    return str(ipaddress.IPv6Address(words) if v6 else ipaddress.IPv4Address(words)), int(port, 16)
