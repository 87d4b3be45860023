"""
DDS domains claimed for the life of a test or a benchmark run, so two never share one.

Two system-test runs, or a test run and a benchmark, on one machine must not hear each
other: the ROS_DOMAIN_ID of each must be its own. A pid-derived id (the old rule) collides
whenever two pids agree modulo the range. Here an id is taken by an exclusive ``flock`` on
``<lock_dir>/<id>.lock`` (default ``$TMPDIR/hrl_search-domains``), held until the claim is
released or its process ends (the kernel drops the lock of a dead process, so a crash leaves
no stale claim). An id whose lock another open file holds is skipped, and so is an id that a
running process of this machine has in its environment (``ROS_DOMAIN_ID`` in
``/proc/<pid>/environ``, where readable): a demo or a node started by hand takes no lock.
"""

from __future__ import annotations

from collections.abc import Iterable
import errno
import fcntl
import os
from pathlib import Path
import tempfile
from types import TracebackType

DOMAINS = range(1, 101)
"""Ids the tests and benchmarks claim from: within Fast DDS's range (0-232 on Linux), below
the ids people pick by hand for a session (100 and up)."""


def default_lock_dir() -> Path:
    """Return the machine's folder of domain locks (shared by every user: sticky, 1777)."""
    return Path(tempfile.gettempdir()) / 'hrl_search-domains'


def domains_in_use(proc: Path = Path('/proc')) -> set[int]:
    """
    Return the ROS_DOMAIN_IDs that running processes of this machine have in their environment.

    Processes whose environment cannot be read (another user's, without root) are not seen.
    """
    used: set[int] = set()
    for entry in proc.glob('[0-9]*/environ'):
        try:
            environ = entry.read_bytes()
        except OSError:
            continue
        for variable in environ.split(b'\0'):
            if variable.startswith(b'ROS_DOMAIN_ID='):
                value = variable[len(b'ROS_DOMAIN_ID='):]
                if value.isdigit():
                    used.add(int(value))
    return used


class DomainClaim:
    """A DDS domain id held by this process until :meth:`release` (or the process's end)."""

    def __init__(self, domain: int, fd: int, path: Path) -> None:
        self.domain = domain
        """The claimed ROS_DOMAIN_ID."""
        self.path = path
        """The lock file."""
        self._fd: int | None = fd

    def release(self) -> None:
        """Give the id back (idempotent)."""
        if self._fd is not None:
            os.close(self._fd)  # closing the file drops its flock
            self._fd = None

    def __enter__(self) -> int:
        return self.domain

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.release()

    def __repr__(self) -> str:
        return f'DomainClaim({self.domain}, held={self._fd is not None})'


def _lock(path: Path) -> int | None:
    """Return an open descriptor holding ``path``'s exclusive flock, or None if it is held."""
    # Read-only: another user's lock file (mode 644 under their umask) can still be locked;
    # without O_CREAT when it exists (fs.protected_regular refuses O_CREAT on another user's
    # file in a sticky folder).
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        fd = os.open(path, os.O_RDONLY | os.O_CREAT, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return None
        raise
    return fd


def claim_domain(candidates: Iterable[int] = DOMAINS, lock_dir: Path | None = None,
                 skip_in_use: bool = True) -> DomainClaim:
    """
    Claim the first free domain id of ``candidates``; release it when done.

    Every claim opens its own lock file description, so two claims in one process get two
    ids as surely as claims in two processes do.

    :param candidates: ids to try, in order.
    :param lock_dir: the folder of lock files (default :func:`default_lock_dir`).
    :param skip_in_use: skip ids a running process has in its environment (
        :func:`domains_in_use`).
    :return: the claim; ``with claim_domain() as domain:`` holds it for the block.
    :raises RuntimeError: if every candidate is taken.
    """
    folder = lock_dir or default_lock_dir()
    if not folder.is_dir():
        folder.mkdir(parents=True, exist_ok=True)
        try:
            folder.chmod(0o1777)  # every user of the machine claims from the same folder
        except OSError:
            pass
    tried = list(candidates)
    in_use = domains_in_use() if skip_in_use else set()
    for domain in tried:
        if domain in in_use:
            continue
        path = folder / f'{domain}.lock'
        fd = _lock(path)
        if fd is not None:
            return DomainClaim(domain, fd, path)
    span = f'{min(tried)}..{max(tried)}' if tried else 'none'
    raise RuntimeError(f'no free DDS domain among {len(tried)} ids ({span}): each is locked '
                       f'in {folder} or used by a running process')
