"""
A headless mission as a learner's environment: reset with a seed, step with the leader's orders.

For studies the live team does not run: does learning the leader help, and a leader for a
team too large for the exact leader MDP (``leader.MAX_LEADER_STATES``). The mission is
:class:`~hrl_search_core.mission.runner.Mission`'s (the same world, members, sensor, timing,
failure rules and seed pairing as ``scripts/bench.sh mission``); the learner takes the
place of the leader's policy at each decision (every ``decision_period_s`` of sim time)::

    env = MissionEnv(building, prepare('greedy', Tables(building, None)), SensorModel.load())
    observation = env.reset(seed=0)
    while True:
        step = env.step({'member_1': 2})     # or a team action, or None
        if step.done:
            break

An action is one of:

- ``None``: no order (the paper's NOOP);
- a mapping ``{robot name: partition}``: per-robot orders, partition 1..r to work there,
  0 to stand by; robots not named keep their orders. No leader model is needed, so this
  works for any team size;
- an ``int``: a team action in the leader MDP's numbering, 0-based (eq. 2: ``i * r + j``
  sends robot i to partition j + 1, ``p * r + i`` puts robot i on standby, ``p * r + p``
  is NOOP), decoded without building the model.

As for the live leader's policy (``LeaderPolicy.possible``), an order that cannot be
carried out is not given and is counted in :attr:`Step.refused`: an order to a failed
robot (``a_i = 0``: the leader's failure rules put it on standby), or one that changes
nothing (a working robot to its own partition, a robot on standby to standby). The
members' own moves are the policy's members' (any team policy's: ``greedy``'s, or
``greedy/proposed``, the proposed members without a leader model, for a team too large
for one; :func:`~hrl_search_core.mission.team_policies.prepare` builds only the tables a
part reads).

The observation is what a leader may know (the :class:`~hrl_search_core.team.Team`
picture built from heartbeats and reports), never the truth: one array entry per robot,
per partition, per block or per goal, so a team of any size fits.

Reward (ours; the learner may compute its own from the observations): the mission's two
outcomes the benchmark reports, ``reward_found`` per survivor found since the last step
minus ``reward_lost`` per robot destroyed since then. The robots lost are the world's
(a learner is scored on what happened, not on what the leader has heard yet). ``done``
is the mission's end: every survivor found, every robot lost, or the time limit. The end
is judged at the end of a tick (as in :func:`run_mission`), after that tick's decision, so
a find in a decision's tick is rewarded on the step that leads to it and the next step
then returns ``done`` with no reward.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from hrl_search_core.building import Building
from hrl_search_core.mission.runner import Mission, MissionConfig, MissionResult
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.mission.team_policies import TeamPolicy
from hrl_search_core.team import Order
from hrl_search_core.vocabulary import Reason, RobotMode
import numpy as np
from numpy.typing import NDArray

Action = int | Mapping[str, int] | None
"""A leader decision: a team action index, per-robot orders, or None (module docstring)."""


@dataclass(frozen=True)
class Observation:
    """What the leader knows at a decision: the paper's {A, B, C, G, Sb} and a little more."""

    time_s: float
    """Sim time of the decision [s]."""
    robots: tuple[str, ...]
    """Robot names, in building order: the order of every per-robot array."""
    working: NDArray[np.int8]
    """a_i: 1 working, 0 failed (heartbeat lost, fault, low fuel)."""
    active: NDArray[np.int8]
    """sb_i: 1 active, 0 on standby (the paper's convention)."""
    partition: NDArray[np.int64]
    """c_i: assigned partition, 1-based."""
    energy: NDArray[np.float64]
    """Last reported battery charge [0, 1]; NaN before the first heartbeat."""
    silent_s: NDArray[np.float64]
    """Time since the last heartbeat [s]; inf if never heard."""
    partition_status: NDArray[np.int8]
    """b_j: 0 unknown, 1 friendly, 2 hazardous (``BlockStatus``), per partition."""
    block_status: NDArray[np.int8]
    """Last reported status per block, in ``Building.blocks`` order."""
    goals: NDArray[np.int8]
    """g_k: 1 achieved, 0 open, per goal of the building's priors."""


@dataclass(frozen=True)
class Step:
    """What one :meth:`MissionEnv.step` returns."""

    observation: Observation
    reward: float
    done: bool
    found: int
    """Survivors found since the last step."""
    lost: int
    """Robots destroyed since the last step."""
    refused: int
    """Orders of the action that could not be carried out (module docstring)."""


class MissionEnv:
    """
    Headless missions, one per :meth:`reset`, stepped from one leader decision to the next.

    :param building: the building.
    :param policy: a prepared team policy; its members move the robots (its leader is used
        only by :meth:`step_policy`).
    :param sensor: the sensor model frames are drawn from.
    :param config: timing and truth; the live graph's by default.
    :param reward_found: reward per survivor found.
    :param reward_lost: penalty per robot destroyed.
    """

    def __init__(self, building: Building, policy: TeamPolicy, sensor: SensorModel,
                 config: MissionConfig | None = None, reward_found: float = 1.0,
                 reward_lost: float = 1.0) -> None:
        """Keep the mission's inputs; no mission runs before :meth:`reset`."""
        self.building, self.policy, self.sensor = building, policy, sensor
        self.config = config or MissionConfig()
        self.reward_found, self.reward_lost = reward_found, reward_lost
        self._mission: Mission | None = None
        self._counts = (0, 0)

    @property
    def mission(self) -> Mission:
        """
        Return the running one (its world is the truth: for evaluation, not for the leader).

        :raises RuntimeError: before :meth:`reset`.
        """
        if self._mission is None:
            raise RuntimeError('call reset(seed) first')
        return self._mission

    @property
    def done(self) -> bool:
        """Return True once the mission of the last :meth:`reset` has ended."""
        return self.mission.over

    @property
    def result(self) -> MissionResult:
        """Return the mission's result so far (complete once a step is done)."""
        return self.mission.result

    def reset(self, seed: int) -> Observation:
        """
        Start the mission of ``seed`` (as :func:`run_mission`'s) and run to its first decision.

        :return: the observation at the first decision (or at the end, if it ends first).
        """
        self._mission = Mission(self.building, seed, self.policy, self.sensor, self.config)
        self._counts = (0, 0)
        self._mission.advance()
        return self.observe()

    def step(self, action: Action) -> Step:
        """
        Give the action's orders at the pending decision and run to the next one.

        :param action: None, ``{robot: partition or 0}`` or a team action index.
        :return: the next observation, reward, done and what the action refused.
        :raises RuntimeError: before :meth:`reset` or after the mission is done.
        :raises ValueError: for an unknown robot, a partition outside 0..r or an action
            index outside 0..p r + p.
        """
        mission = self._running()
        orders, refused = self._orders(self._per_robot(action))
        mission.give(orders)
        return self._next(refused)

    def step_policy(self) -> Step:
        """Let the policy's own leader take the pending decision (a baseline, or a teacher)."""
        self._running().decide()
        return self._next(0)

    def observe(self) -> Observation:
        """Return what the leader knows now."""
        mission = self.mission
        team, now = mission.team, mission.now_s
        robots = list(team.robots.values())
        return Observation(
            time_s=now, robots=tuple(r.name for r in robots),
            working=np.array([0 if r.failed else 1 for r in robots], dtype=np.int8),
            active=np.array([0 if r.mode is RobotMode.STANDBY else 1 for r in robots],
                            dtype=np.int8),
            partition=np.array([r.partition for r in robots], dtype=np.int64),
            energy=np.array([r.energy for r in robots], dtype=np.float64),
            silent_s=np.array([np.inf if r.last_heard_s is None else now - r.last_heard_s
                               for r in robots]),
            partition_status=np.array([int(s) for s in team.partition_status], dtype=np.int8),
            block_status=np.array([int(team.block_status[b]) for b in self.building.blocks],
                                  dtype=np.int8),
            goals=np.array([int(g) for g in team.goal_achieved], dtype=np.int8))

    def _running(self) -> Mission:
        mission = self.mission
        if mission.over:
            raise RuntimeError('the mission is done; call reset(seed)')
        return mission

    def _next(self, refused: int) -> Step:
        mission = self.mission
        mission.advance()
        found, lost = mission.result.survivors_found, len(mission.silent)
        new_found, new_lost = found - self._counts[0], lost - self._counts[1]
        self._counts = (found, lost)
        reward = self.reward_found * new_found - self.reward_lost * new_lost
        return Step(self.observe(), float(reward), mission.over, new_found, new_lost, refused)

    def _per_robot(self, action: Action) -> dict[str, int]:
        """Return an action as ``{robot: partition or 0}``, checked."""
        names, r = self.building.robot_names, self.building.n_partitions
        if action is None:
            return {}
        if isinstance(action, (int, np.integer)):
            p, index = len(names), int(action)
            if not 0 <= index <= p * r + p:
                raise ValueError(f'team action {index} outside 0..{p * r + p}')
            if index < p * r:
                return {names[index // r]: index % r + 1}
            return {names[index - p * r]: 0} if index < p * r + p else {}
        for name, partition in action.items():
            if name not in names:
                raise ValueError(f'no robot {name!r}; robots: {", ".join(names)}')
            if not 0 <= partition <= r:
                raise ValueError(f'partition {partition} for {name} outside 0..{r} '
                                 '(0 = standby)')
        return dict(action)

    def _orders(self, wanted: dict[str, int]) -> tuple[list[Order], int]:
        """Carry the possible orders out on the team; return them and the count refused."""
        team = self.mission.team
        orders, refused = [], 0
        for name, partition in wanted.items():
            robot = team.robots[name]
            working = robot.mode is RobotMode.WORKING
            if (robot.failed or robot.mode is RobotMode.UNKNOWN
                    or (partition == 0 and not working)
                    or (working and partition == robot.partition)):
                refused += 1
                continue
            if partition == 0:
                orders.append(team.stand_by(name, 'learner: standby'))
            else:
                team.assign(name, partition)
                orders.append(Order(name, partition, False, Reason.POLICY,
                                    f'learner: partition {partition}'))
        return orders, refused
