"""
Q-table files: compressed numpy with a header, written atomically.

A file is an ``.npz`` (``numpy.savez_compressed``) holding ``q`` (float64,
shape (S, A)) and ``header`` (a JSON string): format version, model name,
sizes, parameters and the SHA-256 of ``q``'s bytes. :func:`save_qtable`
writes a temporary file in the target's directory, fsyncs it, renames it over
the target and fsyncs the directory, so a crash leaves the old file or the new
one, never a torn one. :func:`load_qtable` refuses a file for another model or
size, and a damaged one, with :class:`QTableError`.
"""

from __future__ import annotations

from dataclasses import dataclass
import hashlib
import json
import logging
import os
from pathlib import Path
import tempfile
from typing import Any
import zipfile

import numpy as np
from numpy.typing import NDArray

_LOG = logging.getLogger(__name__)

FORMAT_VERSION = 1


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
    fd, tmp_name = tempfile.mkstemp(prefix=f'.{target.name}.', suffix='.tmp',
                                    dir=target.parent)
    try:
        with os.fdopen(fd, 'wb') as handle:
            np.savez_compressed(handle, q=table, header=np.array(header))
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
    _LOG.debug('saved Q-table %s %s to %s', model, table.shape, target)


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
