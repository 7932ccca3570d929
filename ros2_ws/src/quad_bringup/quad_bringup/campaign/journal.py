"""The campaign journal: one JSON line per finished flight, appended as results arrive.

Each line is ``{"key": <content hash>, ...record}``, written with one ``write`` on a file
opened ``O_APPEND`` and flushed to disk (``fsync``) before the next result is taken, so a
campaign killed at any instant (``kill -9`` included) leaves every finished flight in the
journal and at most one torn last line, which :meth:`Journal.read` skips (and counts). A
rerun reads it and flies only the flights whose key is not there. Records of other keys
(an older code version, another spec in the same directory) are kept and ignored.

One campaign at a time owns a directory: :meth:`Journal.lock` takes an exclusive
``flock`` on ``journal.lock``, which the kernel releases when the process ends, however it ends.
"""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from quad_bringup.campaign.identity import canonical_json
from quad_bringup.campaign.spec import CampaignError


@dataclass(frozen=True)
class JournalContents:
    """What :meth:`Journal.read` found.

    Attributes
    ----------
    records : mapping of str to mapping
        The last record of each key.
    skipped : int
        Lines that are not a complete record (a torn last line after a kill).
    """

    records: Mapping[str, Mapping[str, Any]]
    skipped: int


class Journal:
    """The append-only result journal of a campaign directory (see the module docstring)."""

    def __init__(self, directory: Path) -> None:
        self.path = Path(directory) / "journal.jsonl"
        self._lock_path = Path(directory) / "journal.lock"
        self._fd: int | None = None
        self._lock_fd: int | None = None

    def lock(self) -> None:
        """Own the directory, or fail at once when another campaign does.

        Raises
        ------
        CampaignError
            Another process holds the lock.
        """
        fd = os.open(self._lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise CampaignError(f"{self.path.parent}: another campaign is running in this directory") from None
        self._lock_fd = fd

    def read(self) -> JournalContents:
        """Every complete record, by key (a later line for a key replaces an earlier one)."""
        records: dict[str, Mapping[str, Any]] = {}
        skipped = 0
        if not self.path.exists():
            return JournalContents(records, 0)
        with self.path.open("rb") as stream:
            for line in stream:
                try:
                    record = json.loads(line)
                except (json.JSONDecodeError, UnicodeDecodeError):
                    skipped += 1
                    continue
                if not line.endswith(b"\n") or not isinstance(record, dict) or not isinstance(record.get("key"), str):
                    skipped += 1
                    continue
                records[record["key"]] = record
        return JournalContents(records, skipped)

    def append(self, key: str, record: Mapping[str, Any]) -> None:
        """Append one record and flush it to disk."""
        if self._fd is None:
            self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            self._terminate_torn_line()
        line = memoryview((canonical_json({"key": key, **record}) + "\n").encode())
        while line:  # os.write may write less than asked (it does not on a local file, but finish the line if so)
            line = line[os.write(self._fd, line) :]
        os.fsync(self._fd)

    def _terminate_torn_line(self) -> None:
        """End a torn last line left by a kill, so the next record starts on its own line."""
        size = os.fstat(self._fd).st_size
        if size:
            with self.path.open("rb") as stream:
                stream.seek(size - 1)
                if stream.read(1) != b"\n":
                    os.write(self._fd, b"\n")

    def close(self) -> None:
        """Close the journal and release the directory."""
        for fd in (self._fd, self._lock_fd):
            if fd is not None:
                os.close(fd)
        self._fd = self._lock_fd = None
