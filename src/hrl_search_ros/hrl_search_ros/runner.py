"""
The ``main()`` of every hrl_search node: ``--help``, start-up errors, spin, clean shutdown.

A node constructor raises :class:`StartupError` (or rclpy raises an invalid-parameter error)
for a wrong parameter, a missing or malformed building file or a robot the building does not
name; :func:`run_node` then logs that one line, naming the file or parameter and the fix, and
exits 2, without a traceback.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
import re
import signal
import sys
from types import FrameType

from hrl_search_core.building import Building, BuildingError, load_building, Robot
from hrl_search_ros.auth import KeyFileError, read_key_file, TeamAuth
from hrl_search_ros.node_help import node_help, wants_help
import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

EXIT_STARTUP_ERROR = 2
EXIT_INTERRUPTED = 130
"""A node stopped by a signal before it was up (the shell's code for SIGINT)."""
SPIN_WAKE_S = 0.2


class StartupError(Exception):
    """A node cannot start as configured; the message names what, where and the fix."""


def run_node(make_node: Callable[[], Node], package: str, executable: str, description: str,
             args: list[str] | None = None) -> int:
    """
    Run one node until Ctrl-C or shutdown; return the process exit code.

    :param make_node: the node's constructor (called after ``rclpy.init``).
    :param package: its package, for ``--help``.
    :param executable: its executable name, for ``--help`` and error lines.
    :param description: what it does (the class docstring), for ``--help``.
    :param args: the command line; None = ``sys.argv``.
    :return: 0 after a normal shutdown, :data:`EXIT_STARTUP_ERROR` if the node cannot start,
        :data:`EXIT_INTERRUPTED` if a signal stopped it while starting.
    """
    argv = sys.argv if args is None else args
    if wants_help(argv):
        print(node_help(package, executable, description, f'{executable}.yaml'))
        return 0
    # Our own handlers: SIGINT and SIGTERM end the start-up with KeyboardInterrupt, and the
    # spin below, while the context is still valid, so the node saves and logs its last
    # words (to /rosout too) before rclpy shuts down; rclpy's handlers would shut the
    # context down first.
    try:
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except rclpy_implementation.RCLError as error:  # a --params-file missing or not YAML
        # One line, without rcl's C source locations (", at /project/src/...:123").
        text = re.sub(r',? at /\S+', '', ' '.join(str(error).split()))
        print(f'[FATAL] [{executable}]: cannot start: {text}; a valid file with every parameter: '
              f'share/{package}/config/{executable}.yaml', file=sys.stderr)
        return EXIT_STARTUP_ERROR
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        node = make_node()
    except (StartupError, InvalidParameterValueException,
            InvalidParameterTypeException) as error:
        rclpy.logging.get_logger(executable).fatal(f'cannot start: {error}')
        rclpy.try_shutdown()
        return EXIT_STARTUP_ERROR
    except KeyboardInterrupt:  # stopped while starting: nothing to save yet
        rclpy.logging.get_logger(executable).info('stopped while starting')
        rclpy.try_shutdown()
        return EXIT_INTERRUPTED
    # One thread: a node that needs work beside its executor's has a thread of its own
    # (the member's heartbeat, hrl_search_ros.heartbeat_thread).
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    # While spinning, a signal only asks the loop to end: an exception raised by a Python
    # handler lands wherever the main thread is, and inside rclpy's C++ (a take converting
    # a message, which subscribe_draining does many times a wake) pybind11 turns it into
    # "RuntimeError: Unable to convert call argument" and the node ends with a traceback.
    stop: list[int] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda signum, frame: stop.append(signum))
    try:
        while rclpy.ok() and not stop:
            # A bounded wait, so the loop sees the signal even when nothing arrives (a node on
            # sim time before /clock has no timer to wake it).
            executor.spin_once(timeout_sec=SPIN_WAKE_S)
    except ExternalShutdownException:
        pass
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not cut the save
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def building_from_parameter(path: str) -> Building:
    """
    Load the building named by a node's ``building_file`` parameter.

    :param path: the parameter's value; empty = the embedded paper building.
    :raises StartupError: naming the parameter, the file (and line) and the fix.
    """
    try:
        return load_building(path or None)
    except (BuildingError, OSError) as error:
        raise StartupError(
            f'parameter building_file={path!r}: {error}; fix the file, or give another with '
            '-p building_file:=FILE (empty = the embedded paper building)') from None


def robot_of_building(building: Building, name: str, where: str) -> Robot:
    """
    Return the building's robot ``name``.

    :param where: how the name was given, e.g. ``'parameter robot_name'``.
    :raises StartupError: naming the robot, the building and the fix.
    """
    try:
        return building.robot(name)
    except KeyError:
        raise StartupError(
            f'{where}={name!r}: building {building.name!r} has no such robot (it has '
            f'{", ".join(building.robot_names)}); start the member in one of their namespaces '
            'or set -p robot_name:=NAME') from None


TEAM_KEY_DESCRIPTION = (
    'File of the team key (mode 600) that signs and checks heartbeats, block reports and '
    'orders (HMAC-SHA256); empty = no authentication')


def team_auth_from_parameter(path: str) -> TeamAuth | None:
    """
    Return the team's authentication of a node's ``team_key_file`` parameter.

    :param path: the parameter's value; empty = authentication off (None).
    :raises StartupError: naming the parameter, the file and the fix.
    """
    if not path:
        return None
    try:
        return TeamAuth(read_key_file(Path(path)))
    except KeyFileError as error:
        raise StartupError(f'parameter team_key_file: {error}') from None
