"""
Q-table files: numpy archives with a header, written atomically.

Two kinds, both ``.npz`` with a ``header`` (a JSON string: format version, model name,
sizes, parameters and a SHA-256 of the arrays):

- a full table (format 1, :func:`save_qtable`): ``q`` (float64, shape (S, A)), compressed;
- a delta (format 2, :func:`save_qtable_delta`): only the rows that differ from a base
  table everyone can rebuild (a member's base is Q of the member MDP's solution, from the
  shared cache), as ``rows`` (int64, sorted) and ``q_rows`` (float64, (n, A)), plus the
  base's identity (:func:`base_id`). A member's table after a mission differs from its base
  in a few hundred rows: kilobytes, not the 176 MB of the paper building's full table.

Every file is written to a temporary file in the target's directory, fsynced, renamed over
the target and the directory fsynced, so a crash leaves the old file or the new one, never
a torn one. The loaders refuse a file for another model, size or base, and a damaged one,
with :class:`QTableError`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import hashlib
import json
import logging
import os
from pathlib import Path
import tempfile
from typing import Any, BinaryIO
import zipfile

import numpy as np
from numpy.typing import NDArray

_LOG = logging.getLogger(__name__)

FORMAT_VERSION = 1
DELTA_FORMAT_VERSION = 2


class QTableError(ValueError):
    """A Q-table file that cannot be used here; the message says why."""


@dataclass(frozen=True)
class QTableFile:
    """A loaded Q-table and its header."""

    q: NDArray[np.float64]
    """Q, shape (S, A)."""
    model: str
    """Model name, e.g. ``'leader'`` or ``'member'``."""
    sizes: dict[str, int]
    """Model sizes, e.g. ``{'n_agents': 3, ...}``; always holds n_states and n_actions."""
    params: dict[str, Any]
    """Model parameters the table was learned with (JSON values)."""


def _checksum(q: NDArray[np.float64]) -> str:
    return hashlib.sha256(np.ascontiguousarray(q, dtype='<f8').tobytes()).hexdigest()


def save_qtable(path: str | Path, q: NDArray[np.float64], model: str,
                sizes: dict[str, int] | None = None,
                params: dict[str, Any] | None = None) -> None:
    """
    Write a Q-table atomically (temp file, fsync, rename, fsync of the directory).

    :param path: target file; its directory must exist.
    :param q: Q, shape (S, A).
    :param model: model name stored in the header.
    :param sizes: model sizes; n_states and n_actions are added from q's shape.
    :param params: model parameters (JSON-serialisable).
    :raises ValueError: if q is not 2-D or params are not JSON-serialisable.
    :raises OSError: if writing fails; the previous file, if any, is left as it was.
    """
    table = np.ascontiguousarray(q, dtype=np.float64)
    if table.ndim != 2:
        raise ValueError(f'q must have shape (S, A), got {table.shape}')
    target = Path(path)
    all_sizes = dict(sizes or {})
    all_sizes.update(n_states=int(table.shape[0]), n_actions=int(table.shape[1]))
    header = json.dumps({'format': FORMAT_VERSION, 'model': model, 'sizes': all_sizes,
                         'params': params or {}, 'sha256': _checksum(table)}, sort_keys=True)
    write_atomically(target, lambda handle: np.savez_compressed(
        handle, q=table, header=np.array(header)))
    _LOG.debug('saved Q-table %s %s to %s', model, table.shape, target)


def write_atomically(target: Path, write: Callable[[BinaryIO], object]) -> None:
    """Write a file with ``write``: temp file, fsync, rename over ``target``, fsync dir."""
    fd, tmp_name = tempfile.mkstemp(prefix=f'.{target.name}.', suffix='.tmp',
                                    dir=target.parent)
    try:
        with os.fdopen(fd, 'wb') as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        try:
            os.unlink(tmp_name)
        except FileNotFoundError:
            pass
        raise
    dir_fd = os.open(target.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def load_qtable(path: str | Path, model: str | None = None,
                sizes: dict[str, int] | None = None) -> QTableFile:
    """
    Read a Q-table, checking its header, checksum and (if given) model and sizes.

    :param path: file written by :func:`save_qtable`.
    :param model: expected model name; None accepts any.
    :param sizes: expected sizes; every key given must match the header's.
    :return: the table and header.
    :raises QTableError: if the file is missing, damaged, of another format, model or size.
    """
    source = Path(path)
    try:
        with np.load(source, allow_pickle=False) as data:
            q = np.array(data['q'], dtype=np.float64)
            header = json.loads(str(data['header']))
    except FileNotFoundError as exc:
        raise QTableError(f'{source}: no such Q-table file') from exc
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise QTableError(f'{source}: not a readable Q-table file ({exc})') from exc
    if header.get('format') != FORMAT_VERSION:
        raise QTableError(f'{source}: format {header.get("format")!r}, expected '
                          f'{FORMAT_VERSION}')
    if header.get('sha256') != _checksum(q):
        raise QTableError(f'{source}: checksum mismatch, the table is damaged')
    if model is not None and header.get('model') != model:
        raise QTableError(f'{source}: Q-table for model {header.get("model")!r}, '
                          f'expected {model!r}')
    stored = header.get('sizes', {})
    for key, value in (sizes or {}).items():
        if stored.get(key) != value:
            raise QTableError(f'{source}: Q-table has {key}={stored.get(key)!r}, expected '
                              f'{value!r} (a table for another size)')
    return QTableFile(q=q, model=str(header.get('model')), sizes=dict(stored),
                      params=dict(header.get('params', {})))


@dataclass(frozen=True)
class QTableDelta:
    """The rows of a Q-table that differ from its base, and the header."""

    rows: NDArray[np.int64]
    """State indices, sorted, unique."""
    q_rows: NDArray[np.float64]
    """Q of those states, shape (len(rows), A)."""
    model: str
    sizes: dict[str, int]
    params: dict[str, Any]


def base_id(values: NDArray[np.float64], gamma: float, sizes: dict[str, int]) -> str:
    """
    Return the identity of a base table made from MDP values: a hash of what makes it.

    A member's base is ``MemberMDP.q_backup(values, gamma)``: the values (from the shared
    cache), the discount and the model's sizes fix it.
    """
    digest = hashlib.sha256(np.ascontiguousarray(values, dtype='<f8').tobytes())
    digest.update(json.dumps({'gamma': float(gamma), 'sizes': sizes}, sort_keys=True).encode())
    return digest.hexdigest()


def _delta_checksum(rows: NDArray[np.int64], q_rows: NDArray[np.float64]) -> str:
    digest = hashlib.sha256(np.ascontiguousarray(rows, dtype='<i8').tobytes())
    digest.update(np.ascontiguousarray(q_rows, dtype='<f8').tobytes())
    return digest.hexdigest()


def save_qtable_delta(path: str | Path, rows: NDArray[np.int64], q_rows: NDArray[np.float64],
                      model: str, base: str, sizes: dict[str, int],
                      params: dict[str, Any] | None = None) -> None:
    """
    Write the rows of a Q-table that differ from its base, atomically.

    :param path: target file; its directory must exist.
    :param rows: state indices, unique.
    :param q_rows: Q of those states, shape (len(rows), A).
    :param model: model name stored in the header.
    :param base: identity of the base table (:func:`base_id`).
    :param sizes: model sizes; must hold n_states and n_actions.
    :param params: model parameters (JSON-serialisable).
    :raises ValueError: if the shapes disagree or a row is out of range.
    :raises OSError: if writing fails; the previous file, if any, is left as it was.
    """
    order = np.argsort(rows, kind='stable')
    index = np.ascontiguousarray(np.asarray(rows, dtype=np.int64)[order])
    table = np.ascontiguousarray(np.asarray(q_rows, dtype=np.float64)[order])
    if table.ndim != 2 or table.shape != (index.size, sizes['n_actions']):
        raise ValueError(f'q_rows must have shape ({index.size}, {sizes["n_actions"]}), '
                         f'got {table.shape}')
    if index.size and (index[0] < 0 or index[-1] >= sizes['n_states']
                       or np.any(np.diff(index) == 0)):
        raise ValueError(f'rows must be unique states in 0..{sizes["n_states"] - 1}')
    header = json.dumps({'format': DELTA_FORMAT_VERSION, 'model': model, 'sizes': sizes,
                         'params': params or {}, 'base': base,
                         'sha256': _delta_checksum(index, table)}, sort_keys=True)
    target = Path(path)
    write_atomically(target, lambda handle: np.savez(
        handle, rows=index, q_rows=table, header=np.array(header)))
    _LOG.debug('saved %d Q-table rows of %s to %s', index.size, model, target)


def read_header(path: str | Path) -> dict[str, Any]:
    """
    Return the header of a Q-table file of either kind.

    :raises QTableError: if the file is missing or not a Q-table file.
    """
    source = Path(path)
    try:
        with np.load(source, allow_pickle=False) as data:
            header = json.loads(str(data['header']))
    except FileNotFoundError as exc:
        raise QTableError(f'{source}: no such Q-table file') from exc
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise QTableError(f'{source}: not a readable Q-table file ({exc})') from exc
    if not isinstance(header, dict):
        raise QTableError(f'{source}: the header is not a JSON object')
    return header


def load_qtable_delta(path: str | Path, model: str, base: str,
                      sizes: dict[str, int]) -> QTableDelta:
    """
    Read a delta file, checking its header, checksum, model, sizes, base and rows.

    :raises QTableError: if the file is missing, damaged, or for another model, size or base.
    """
    source = Path(path)
    try:
        with np.load(source, allow_pickle=False) as data:
            rows = np.array(data['rows'], dtype=np.int64)
            q_rows = np.array(data['q_rows'], dtype=np.float64)
            header = json.loads(str(data['header']))
    except FileNotFoundError as exc:
        raise QTableError(f'{source}: no such Q-table file') from exc
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise QTableError(f'{source}: not a readable Q-table delta ({exc})') from exc
    if header.get('format') != DELTA_FORMAT_VERSION:
        raise QTableError(f'{source}: format {header.get("format")!r}, expected '
                          f'{DELTA_FORMAT_VERSION}')
    if header.get('sha256') != _delta_checksum(rows, q_rows):
        raise QTableError(f'{source}: checksum mismatch, the file is damaged')
    if header.get('model') != model:
        raise QTableError(f'{source}: Q-table for model {header.get("model")!r}, '
                          f'expected {model!r}')
    stored = header.get('sizes', {})
    for key, value in sizes.items():
        if stored.get(key) != value:
            raise QTableError(f'{source}: Q-table has {key}={stored.get(key)!r}, expected '
                              f'{value!r} (a table for another size)')
    if header.get('base') != base:
        raise QTableError(f'{source}: the rows are a delta on another base table (another '
                          'member MDP solution or discount)')
    if (q_rows.shape != (rows.size, sizes['n_actions'])
            or (rows.size and (rows[0] < 0 or rows[-1] >= sizes['n_states']
                               or np.any(np.diff(rows) <= 0)))):
        raise QTableError(f'{source}: rows out of range or unsorted')
    return QTableDelta(rows=rows, q_rows=q_rows, model=model, sizes=dict(stored),
                       params=dict(header.get('params', {})))
