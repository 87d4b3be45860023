"""
Parameters a node may change while it runs (``ros2 param set``, a SetParameters call).

rclpy first checks a new value against the parameter's descriptor (type, range,
read-only); :class:`LiveParameters` then checks what a range cannot say (one parameter
against another: a heartbeat timeout longer than the heartbeat period) and, once the value
is set, applies it (a timer re-created with its new period, a config replaced). A parameter
without an applier stays read-only in its descriptor, so it is refused before any of this.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

Check = Callable[[Mapping[str, Any]], str | None]
"""Given every live parameter's value after the change, return why it is refused, or None."""


class LiveParameters:
    """Check and apply run-time changes of a node's writable parameters."""

    def __init__(self, node: Node, appliers: Mapping[str, Callable[[Any], None]],
                 checks: tuple[Check, ...] = ()) -> None:
        """
        Register the node's set-parameter callbacks.

        :param node: the node, its parameters already declared.
        :param appliers: parameter name -> what applies a new value (called after the set).
        :param checks: cross-checks over the values after the change; the first reason
            refuses the whole set.
        """
        self._node = node
        self._appliers = dict(appliers)
        self._checks = checks
        node.add_on_set_parameters_callback(self._check)
        node.add_post_set_parameters_callback(self._apply)

    def values_after(self, parameters: list[Parameter]) -> dict[str, Any]:
        """Return each live parameter's value as it would be after ``parameters`` are set."""
        values = {name: self._node.get_parameter(name).value for name in self._appliers}
        values.update({p.name: p.value for p in parameters if p.name in self._appliers})
        return values

    def _check(self, parameters: list[Parameter]) -> SetParametersResult:
        values = self.values_after(parameters)
        for check in self._checks:
            reason = check(values)
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _apply(self, parameters: list[Parameter]) -> None:
        for parameter in parameters:
            apply = self._appliers.get(parameter.name)
            if apply is not None:
                apply(parameter.value)
                self._node.get_logger().info(f'parameter {parameter.name} := {parameter.value}')


def below(short: str, long: str) -> Check:
    """Return a check that parameter ``short`` stays below parameter ``long``."""
    def check(values: Mapping[str, Any]) -> str | None:
        if values[short] >= values[long]:
            return f'{short} ({values[short]}) must be below {long} ({values[long]})'
        return None
    return check
