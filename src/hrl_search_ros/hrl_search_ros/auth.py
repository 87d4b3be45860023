"""
The team's own message authentication: HMAC-SHA256 with a per-team key, and replay checks.

The DDS in the PyPI wheels has no security plugins (no SROS2), so anyone on the domain can
publish on the team's topics. The team signs the messages that steer it (Heartbeat,
BlockStatus, Assignment): ``mac`` is HMAC-SHA256, under the team key, of
:func:`canonical_bytes` of the message (its type name and every field but ``mac``, in
declaration order). A receiver with the key drops a message without a valid ``mac``, and
one whose ``(sequence, stamp)`` is not newer than the sender's last accepted
(:class:`ReplayGuard`); the receivers' stamp checks (``validation.check_stamp``) bound how
old a message may be. Without a key (``team_key_file`` empty) nothing is signed or checked,
so a plain publisher still works. Only ``hmac``, ``hashlib`` and the standard library.
"""

from __future__ import annotations

import hashlib
import hmac
import math
import os
from pathlib import Path
import secrets
import stat
import struct
from typing import Any

from hrl_search_ros.validation import MalformedMessage

MAC_SIZE = 32
"""Bytes of an HMAC-SHA256, the length of every message's ``mac`` field."""
MIN_KEY_BYTES = 16
KEY_BYTES = 32
"""The size of a key :func:`make_key_file` writes."""
_NAN = struct.pack('>I', 0x7FC00000)
_FLOATS = {'float': '>f', 'double': '>d'}


class KeyFileError(Exception):
    """A key file that cannot be used; the message names the file and the fix."""


def canonical_bytes(message: Any) -> bytes:
    """
    Return the bytes a message's ``mac`` is computed over.

    The message's type name, then each field but ``mac`` in declaration order, each with a
    tag: integers as 8 bytes big-endian, ``float`` fields as the 4 bytes of their float32
    (what arrives, so sender and receiver agree) and every NaN as one pattern, strings as
    their UTF-8 length and bytes, arrays as their length and elements, nested messages
    recursively. The type name keeps a signed Heartbeat from passing as another type.
    """
    out = bytearray(type(message).__name__.encode() + b'\0')
    _encode_fields(message, out)
    return bytes(out)


def _encode_fields(message: Any, out: bytearray) -> None:
    for field, kind in message.get_fields_and_field_types().items():
        if field != 'mac':
            _encode(getattr(message, field), kind, out)


def _encode(value: Any, kind: str, out: bytearray) -> None:
    if hasattr(value, 'get_fields_and_field_types'):
        out += b'm'
        _encode_fields(value, out)
    elif isinstance(value, str):
        data = value.encode()
        out += b's' + len(data).to_bytes(4, 'big') + data
    elif isinstance(value, (bool, int)) and not isinstance(value, float):
        out += b'i' + int(value).to_bytes(8, 'big', signed=True)
    elif isinstance(value, float):
        packed = _NAN if math.isnan(value) else struct.pack(_FLOATS.get(kind, '>d'), value)
        out += b'f' + packed
    else:  # an array or sequence: numpy array, array.array, list or bytes
        items = list(value)
        element = kind.split('[')[0].removeprefix('sequence<').rstrip('>')
        out += b'a' + len(items).to_bytes(4, 'big')
        for item in items:
            _encode(item.item() if hasattr(item, 'item') else item, element, out)


class TeamAuth:
    """Sign outgoing and verify incoming messages with the team key."""

    def __init__(self, key: bytes) -> None:
        """Use ``key`` (at least :data:`MIN_KEY_BYTES` bytes)."""
        if len(key) < MIN_KEY_BYTES:
            raise ValueError(f'a team key has at least {MIN_KEY_BYTES} bytes, got {len(key)}')
        self._key = key

    def mac(self, message: Any) -> bytes:
        """Return the HMAC-SHA256 of the message's canonical bytes."""
        return hmac.new(self._key, canonical_bytes(message), hashlib.sha256).digest()

    def sign(self, message: Any) -> Any:
        """Set the message's ``mac`` and return the message."""
        message.mac = list(self.mac(message))
        return message

    def verify(self, message: Any) -> None:
        """
        Check the message's ``mac``.

        :raises MalformedMessage: naming ``mac`` if it is missing (all zero) or wrong.
        """
        received = bytes(bytearray(int(b) for b in message.mac))
        if not any(received):
            raise MalformedMessage('mac', 'unsigned (the team authenticates its messages)')
        if not hmac.compare_digest(received, self.mac(message)):
            raise MalformedMessage('mac', 'wrong HMAC-SHA256 (another key, or altered)')


class ReplayGuard:
    """
    Per sender, accept only messages newer than the last accepted one.

    A sender's stamps only grow (one sim clock), and its sequence grows with them: a message
    whose (stamp, sequence) is not after the last accepted one's is a duplicate or a replay,
    also one captured before the sender restarted with a sequence the restarted sender has
    not reached yet. A restarted sender begins again at sequence 0 with newer stamps and is
    accepted.
    """

    def __init__(self) -> None:
        """Start with no sender heard."""
        self._last: dict[str, tuple[int, float]] = {}

    def check(self, sender: str, sequence: int, stamp_s: float) -> None:
        """
        Raise if the message repeats or precedes the sender's last accepted one.

        :raises MalformedMessage: naming ``sequence``.
        """
        last = self._last.get(sender)
        if last is not None and (stamp_s, sequence) <= (last[1], last[0]):
            raise MalformedMessage('sequence', f'{sequence} at {stamp_s:.2f} s repeats or '
                                   f'precedes {last[0]} at {last[1]:.2f} s')

    def accept(self, sender: str, sequence: int, stamp_s: float) -> None:
        """Note the sender's last accepted message (after every other check passed)."""
        self._last[sender] = (sequence, stamp_s)


def read_key_file(path: Path) -> bytes:
    """
    Read a team key from a file only its owner may read.

    :raises KeyFileError: naming the file and the fix, if it is missing, readable or
        writable by group or others, or shorter than :data:`MIN_KEY_BYTES`.
    """
    try:
        mode = path.stat().st_mode
        if mode & (stat.S_IRWXG | stat.S_IRWXO):
            raise KeyFileError(
                f'team key file {path} is open to group or others (mode '
                f'{stat.S_IMODE(mode):04o}); run chmod 600 {path}')
        key = path.read_bytes()
    except OSError as error:
        raise KeyFileError(f'team key file {path}: {error.strerror}; make one with '
                           f'scripts/demo.sh, or give another') from None
    if len(key) < MIN_KEY_BYTES:
        raise KeyFileError(f'team key file {path} has {len(key)} bytes, at least '
                           f'{MIN_KEY_BYTES} needed; write a new one (mode 600)')
    return key


def default_key_file() -> Path:
    """Return ``$XDG_CONFIG_HOME/hrl_search/team.key`` (``~/.config`` by default)."""
    config = os.environ.get('XDG_CONFIG_HOME') or str(Path.home() / '.config')
    return Path(config) / 'hrl_search' / 'team.key'


def make_key_file(path: Path) -> bool:
    """
    Write a new random key to ``path`` (mode 600) unless a file is already there.

    :return: True if a key was written.
    """
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        return False
    with os.fdopen(fd, 'wb') as out:
        out.write(secrets.token_bytes(KEY_BYTES))
    return True
