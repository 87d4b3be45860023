"""Helpers shared by the system tests: where things are installed, and node processes."""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess

ROOT = Path(__file__).resolve().parents[2]
INSTALL = ROOT / 'ros_ws' / 'install'
SUPPORT = Path(__file__).resolve().parent
SCRIPTS = ROOT / 'scripts'


def executable(package: str, name: str) -> str:
    """Return the installed executable ``name`` of ``package`` (what ``ros2 run`` execs)."""
    path = INSTALL / package / 'lib' / package / name
    assert path.is_file(), f'{path} is missing: run scripts/setup.sh'
    return str(path)


class Processes:
    """Start node processes with their output in files; stop them all at the end."""

    def __init__(self, log_dir: Path) -> None:
        self._log_dir = log_dir
        self._running: list[tuple[subprocess.Popen[bytes], Path]] = []

    def start(self, name: str, command: list[str]) -> subprocess.Popen[bytes]:
        """Start ``command``; its stdout and stderr go to ``<tmp>/<name>.log``."""
        log = self._log_dir / f'{name}.log'
        with open(log, 'wb') as out:
            process = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL, start_new_session=True)
        self._running.append((process, log))
        return process

    def log(self, process: subprocess.Popen[bytes]) -> str:
        """Return what the process printed so far."""
        for candidate, log in self._running:
            if candidate is process:
                return log.read_text(errors='replace')
        raise KeyError('not started here')

    def stop(self, process: subprocess.Popen[bytes], timeout_s: float = 10.0) -> int:
        """Stop one process with SIGINT (SIGKILL after ``timeout_s``); return its exit code."""
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)
            try:
                process.wait(timeout_s)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        return process.returncode

    def stop_all(self) -> None:
        """Stop every process still running."""
        for process, _ in self._running:
            self.stop(process)
