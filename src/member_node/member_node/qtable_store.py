"""
A member's Q-table on disk, saved as the rows it changed, without stalling the node.

The table starts from a base every member of the building can rebuild (Q of the member MDP's
solution, from the shared cache); a robot updates a few hundred of its millions of rows in a
mission. :class:`JournaledQLearner` notes every row it updates; :meth:`QTableStore.save`
copies just those rows (microseconds, on the caller's thread) and a writer thread writes
them as a delta file (kilobytes, atomic: temp file, fsync, rename). A member killed while
saving reloads the old file or the new one. Full tables written by earlier versions are
still read, and their changed rows found once on load.
"""

from __future__ import annotations

from pathlib import Path
import threading
import time
from typing import Any

from hrl_search_core.learners import QLearner
from hrl_search_core.qtable_io import (
    base_id, DELTA_FORMAT_VERSION, load_qtable, load_qtable_delta, read_header,
    save_qtable_delta)
import numpy as np
from numpy.typing import NDArray


class JournaledQLearner(QLearner):
    """A QLearner that notes which rows (states) it has changed since its base."""

    def __init__(self, *args: Any, changed: NDArray[np.int64] | None = None,
                 **kwargs: Any) -> None:
        """Create the learner (see QLearner); ``changed`` rows already differ from the base."""
        super().__init__(*args, **kwargs)
        self.changed: set[int] = set() if changed is None else {int(s) for s in changed}

    def update(self, s: int, a: int, r: float, s_next: int, terminated: bool = False) -> float:
        """Note row ``s`` as changed, then apply the update of QLearner.update."""
        self.changed.add(int(s))
        return super().update(s, a, r, s_next, terminated)


class QTableStore:
    """Load and save one robot's Q-table as a delta on its base."""

    def __init__(self, path: Path, model: str, values: NDArray[np.float64], gamma: float,
                 sizes: dict[str, int], params: dict[str, Any]) -> None:
        """
        Describe the file.

        :param path: the robot's file, e.g. ``<cache>/qtables/<building>/<robot>.npz``.
        :param model: model name in the header.
        :param values: the MDP values the base is made from.
        :param gamma: the discount the base is made with.
        :param sizes: n_states and n_actions (and any other sizes to check).
        :param params: parameters stored in the header.
        """
        self.path = path
        self._model = model
        self._sizes = sizes
        self._params = params
        self._base = base_id(values, gamma, sizes)
        self._lock = threading.Lock()
        self._writer: threading.Thread | None = None
        self.last_error: OSError | None = None
        """The error of the last failed write, if any (the old file is then intact)."""
        self.last_saved: tuple[float, int, int] | None = None
        """(wall time [s], rows, file bytes) of the last write that reached the disk."""

    def load_into(self, q: NDArray[np.float64]) -> NDArray[np.int64]:
        """
        Apply the saved table to ``q`` (the base, changed in place); return the changed rows.

        :raises QTableError: if the file is missing, damaged or for another model or base;
            ``q`` is then left as it was.
        """
        if read_header(self.path).get('format') == DELTA_FORMAT_VERSION:
            delta = load_qtable_delta(self.path, self._model, self._base, self._sizes)
            q[delta.rows] = delta.q_rows
            return delta.rows
        full = load_qtable(self.path, self._model, self._sizes).q
        changed = np.flatnonzero(np.any(full != q, axis=1)).astype(np.int64)
        q[changed] = full[changed]
        return changed

    def save(self, learner: JournaledQLearner, wait: bool = False) -> bool:
        """
        Save the learner's changed rows; the file is written by a thread unless ``wait``.

        :return: False if the previous save is still being written (this one is skipped).
        """
        if self._writer is not None and self._writer.is_alive():
            if not wait:
                return False
            self.wait()
        rows = np.fromiter(learner.changed, dtype=np.int64, count=len(learner.changed))
        snapshot = (rows, learner.q[rows])  # fancy indexing copies: the learner goes on
        if wait:
            self._write(*snapshot)
            return True
        self._writer = threading.Thread(target=self._write, args=snapshot, daemon=True,
                                        name='qtable-writer')
        self._writer.start()
        return True

    def wait(self) -> None:
        """Wait until the save being written, if any, is on disk."""
        if self._writer is not None:
            self._writer.join()

    def _write(self, rows: NDArray[np.int64], q_rows: NDArray[np.float64]) -> None:
        with self._lock:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                save_qtable_delta(self.path, rows, q_rows, self._model, self._base,
                                  self._sizes, self._params)
                self.last_saved = (time.time(), int(rows.size), self.path.stat().st_size)
                self.last_error = None
            except OSError as error:
                self.last_error = error
