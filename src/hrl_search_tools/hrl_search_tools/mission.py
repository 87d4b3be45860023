"""
Entry point of ``scripts/demo.sh``: catch interrupts first, then load and run the mission.

Ctrl-C (SIGINT, or SIGTERM) at any moment, as often as it comes, never ends the tool with a
traceback: from the first statement of :func:`main` on, a signal only counts in
:class:`Interrupts`, and the runner (:mod:`hrl_search_tools.mission_run`) polls the count
in every wait. The first one ends the mission wherever it is (loading, the one-time solve,
the start, the watch); the tool stops every process it started and prints what it knows;
one during that shutdown kills the processes still running at once instead of waiting
their grace period. This module imports only the standard library, so the handler is in
place before the heavy imports (rclpy, numpy, the models) start.
"""

from __future__ import annotations

import signal
import sys


class Interrupts:
    """
    SIGINT and SIGTERM as a counter the tool polls: a signal never raises in the middle of it.

    Every wait of the tool is a short poll that looks at :attr:`count`, so an interrupt at
    any moment (solve, start, watch, shutdown) is handled where the tool is, not as a
    KeyboardInterrupt from wherever Python happened to be.
    """

    def __init__(self) -> None:
        """Count nothing yet; call :meth:`install` to catch the signals."""
        self.count = 0

    def install(self) -> None:
        """Catch SIGINT and SIGTERM from now on."""
        signal.signal(signal.SIGINT, self._on_signal)
        signal.signal(signal.SIGTERM, self._on_signal)

    def _on_signal(self, signum: int, frame: object) -> None:
        self.count += 1


INTERRUPTS = Interrupts()


def main(args: list[str] | None = None) -> int:
    """Run the demo; return 0 when every survivor was found, 1 when not, 2 on bad input."""
    INTERRUPTS.install()
    # Imported here, after the handler: loading rclpy and the models takes a second or more.
    from hrl_search_tools import mission_run
    try:
        return mission_run.main(sys.argv[1:] if args is None else args, INTERRUPTS)
    finally:
        # Done: nothing is left to stop. The interpreter's exit puts Python handlers back to
        # the default, under which a late Ctrl-C would kill it (exit -2); ignored, it cannot.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
