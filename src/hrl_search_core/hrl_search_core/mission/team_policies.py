"""
The team policies a headless mission can run: who decides the leader's orders and the moves.

A :class:`TeamPolicy` makes, per mission, one leader (anything with the
:class:`~hrl_search_core.leader_policy.LeaderPolicy` ``decide`` method) and one
:class:`~hrl_search_core.member_agent.MemberAgent` per robot. The live team is ``mdp``,
``q_learning`` or ``proposed`` (the leader node's ``policy`` and the member node's
``learning_rule``); ``random`` and ``greedy`` are baselines.

- ``random``: the leader takes a uniformly random possible action each decision (the
  same possible actions and dwell as the live leader); members move uniformly at random.
- ``greedy``, a frontier baseline: while goals are open, the leader spreads the working
  robots over the partitions that have blocks no report has classified yet (all
  partitions once every block has a report): one reassignment per decision, a robot
  from a partition outside that set, else from the busiest partition to the idlest when
  they differ by two or more, to the idlest (ties to the lowest partition); a robot
  keeps an order for the live leader's dwell (:mod:`~hrl_search_core.greedy_leader`,
  also the leader node's ``policy:=greedy``). A member heads for its assigned partition
  by the shortest route, then to the nearest block of its partition it does not know
  (known blocks age as for every member), through blocks not known hazardous; with none
  left it leaves a hazardous block for the nearest friendly one, else stays.
- ``mdp``: value-iteration leader (``policy_cache.leader_q(..., 'mdp')``) and members on
  the member MDP's Q, no learning, no exploration.
- ``q_learning``: eq. (7) everywhere: the leader's Q trained with eq. (7) on the leader
  MDP from its solution (the live ``q_learning`` leader's settings with the rule
  changed), members learning online with eq. (7) from the member MDP's Q, exploring
  with the live epsilon and learning rate (``prepare``'s ``member_epsilon`` and
  ``member_learning_rate``, the bench's ``--member-epsilon`` and
  ``--member-learning-rate``, set others for both learned teams).
- ``proposed``: eq. (8): the live default (``q_learning`` leader, trained with eq. (8),
  giving no order whose learned advantage is within its training's measured noise,
  ``leader_policy``; members learning online with eq. (8)).

The members of ``mdp``, ``q_learning`` and ``proposed`` are the live team's: they remember
fire and hear their companions' block reports (``MemberAgent(shares_reports=True)``, the
team's extension, ``docs/team.md``); the baselines' members keep the paper's knowledge,
their own frames of the partition they are in, as issue 10 defined them.

A team can also take its leader from one policy and its members from another:
``LEADER/MEMBERS`` (e.g. ``proposed/greedy``, the proposed leader with the frontier
members), so that what the leader and what the members do to a mission's figures can be
told apart on the same seeds (:func:`split_policy`). Each part reads only its own tables,
so ``greedy/proposed`` runs the proposed members on a team too large for the leader MDP
(the frontier leader reads none), and ``proposed/greedy`` a building too large for the
member model.

Members learn within a mission only by default: every mission starts from the same tables
(a mission is a pure function of building, seed and policy); the online updates go to a
copy-on-write view of the shared table (:class:`OverlayLearner`), as the tables of the
paper's building have millions of rows. With ``prepare(..., keep_tables=True)`` each robot
keeps its learner over the missions the policy makes, in the order they run (the live
team's tables kept in its cache, ``scripts/bench.sh live --keep-tables``): a mission then
depends on the ones before it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
import hashlib
from pathlib import Path
import time
from typing import Protocol

from hrl_search_core.building import BlockId, Building, Robot
from hrl_search_core.goal_belief import GoalBelief
from hrl_search_core.greedy_leader import GreedyLeader
from hrl_search_core.leader import LeaderTables
from hrl_search_core.leader.model import LeaderModel
from hrl_search_core.leader_extension import team_leader_mdp
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.learners import (
    EpsilonSchedule, LearnerConfig, q_learning_update, train_batch, value_update)
from hrl_search_core.member import MemberMDP
from hrl_search_core.member_agent import (
    DEFAULT_KNOWLEDGE_TTL_S, DEFAULT_STAY_PERIOD_S, MemberAgent)
from hrl_search_core.member_health import HealthConfig, HealthMonitor
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.policy_cache import (
    CACHE_REVISION, cached_array, LEADER_LEARNING_RATE, leader_policy, leader_solution,
    LEADER_TRAINING_ENVS, LEADER_TRAINING_STEPS, lumped_key, member_values)
from hrl_search_core.solvers import DEFAULT_GAMMA
from hrl_search_core.team import Order, Team, TeamConfig
from hrl_search_core.transit import TransitRisk
from hrl_search_core.vocabulary import BlockStatus, Move
import numpy as np
from numpy.typing import NDArray

POLICIES = ('random', 'greedy', 'mdp', 'q_learning', 'proposed')
"""Team policies, in the benchmark's order."""
BASELINES = ('random', 'greedy')
"""The policies that read no table (a leader or members of any size)."""
MIXED = '/'
"""Separates a team's leader policy from its members' (``proposed/greedy``)."""
MEMBER_ALPHA = 0.1
"""Members' online learning rate (member.yaml ``learning_rate``)."""
MEMBER_EPSILON = 0.05
"""Members' exploration while learning (member.yaml ``epsilon``)."""
DWELL_S = 10.0
"""A robot keeps a leader's policy order this long (leader.yaml ``policy_dwell``) [s]."""


class Leader(Protocol):
    """What a mission needs of a leader: one decision on the team at a sim time."""

    def decide(self, team: Team, now_s: float) -> tuple[int, list[Order]]:
        """Return (the action taken, 0-based; the orders it gives, already on ``team``)."""
        ...


MakeLeader = Callable[[np.random.Generator], Leader]
MakeMember = Callable[[Robot, np.random.Generator], MemberAgent]


@dataclass(frozen=True)
class TeamPolicy:
    """A prepared team policy: makes a mission's leader and members."""

    name: str
    make_leader: MakeLeader
    """Leader of one mission, from the mission's leader stream."""
    make_member: MakeMember
    """Member agent of one robot of one mission, from its exploration stream."""
    prepare_s: float
    """Wall time spent preparing (solving, training, loading caches) [s]."""
    keeps_tables: bool = False
    """True when each robot's learner is kept from mission to mission (:func:`prepare`):
    the missions must then run one after another, in order."""


class FrozenLearner:
    """A planned policy's 'learner': moves from a fixed Q-table, learns nothing."""

    def __init__(self, q: NDArray[np.float64]) -> None:
        """Keep the table (shared, never written)."""
        self.q = q
        self.epsilon = 0.0

    def update(self, s: int, a: int, r: float, s_next: int, terminated: bool = False) -> float:
        """Learn nothing; return 0."""
        return 0.0


class OverlayLearner:
    """
    Online eq. (7) or eq. (8) updates over a shared table, copying a row when it is written.

    The updates are :func:`~hrl_search_core.learners.q_learning_update` and
    :func:`~hrl_search_core.learners.value_update` applied to the two rows involved.

    :param base: the shared Q, shape (S, A), never written.
    :param config: alpha, gamma, rule, epsilon (by update count, as ``QLearner``).
    :param values: V of eq. (8), shape (S,); needed for ``rule='eq8'``.
    """

    def __init__(self, base: NDArray[np.float64], config: LearnerConfig,
                 values: NDArray[np.float64] | None = None) -> None:
        """Start with no row of its own."""
        if config.rule == 'eq8' and values is None:
            raise ValueError('eq8 needs the values V')
        self._base = base
        self.config = config
        self._values = values
        self._rows: dict[int, NDArray[np.float64]] = {}
        self.steps = 0

    @property
    def q(self) -> OverlayLearner:
        """Return the table view (rows by state index)."""
        return self

    def __getitem__(self, s: int) -> NDArray[np.float64]:
        """Return Q(s, .)."""
        row = self._rows.get(s)
        return self._base[s] if row is None else row

    @property
    def epsilon(self) -> float:
        """Return the exploration probability now."""
        return self.config.epsilon.value(self.steps)

    def update(self, s: int, a: int, r: float, s_next: int, terminated: bool = False) -> float:
        """Apply one update to row ``s``; return the TD error."""
        cfg = self.config
        pair = np.stack([self[s], self[s_next]])
        before = float(pair[0, a])
        if cfg.rule == 'eq7':
            q_learning_update(pair, 0, a, r, 1, terminated, cfg.alpha, cfg.gamma)
        else:
            assert self._values is not None
            value_update(pair, 0, a, r, 1, terminated, cfg.alpha, cfg.gamma,
                         np.array([0.0, self._values[s_next]]))
        self._rows[s] = pair[0]
        self.steps += 1
        return (float(pair[0, a]) - before) / cfg.alpha


class RandomMember(MemberAgent):
    """A member that moves uniformly at random (it still stays on standby and on faults)."""

    def choose_move(self) -> Move:
        """Return a uniformly random move."""
        assert self.rng is not None
        return Move(int(self.rng.integers(len(Move))) + 1)


class GreedyMember(MemberAgent):
    """The frontier member of the module docstring."""

    def choose_move(self) -> Move:
        """Head for the assignment, then for the nearest unknown block not through fire."""
        if self.assignment:
            toward = self.route_to(self.assignment)
            if toward is not None:
                return toward
        status = self.state.block_status
        here = self.position
        move = self._first_move(here, lambda b: status[b[1] - 1] == BlockStatus.UNKNOWN)
        if move is None and status[here[1] - 1] == BlockStatus.HAZARDOUS:
            move = self._first_move(here, lambda b: status[b[1] - 1] == BlockStatus.FRIENDLY)
        return Move.STAY if move is None else move

    def _first_move(self, start: BlockId, goal: Callable[[BlockId], bool]) -> Move | None:
        """Return the first move of a shortest path in the partition to a goal block."""
        building, status = self.mdp.building, self.state.block_status
        first: dict[BlockId, Move] = {start: Move.STAY}
        queue = deque([start])
        while queue:
            block = queue.popleft()
            for move in (Move.LEFT, Move.RIGHT, Move.STRAIGHT, Move.BACK):
                nxt = building.move(block, move)
                if (nxt in first or nxt[0] != start[0]
                        or status[nxt[1] - 1] == BlockStatus.HAZARDOUS):
                    continue  # known fire is never a goal, nor on the way to one
                first[nxt] = move if block == start else first[block]
                if goal(nxt):
                    return first[nxt]
                queue.append(nxt)
        return None


class _RandomRows:
    """A Q-table of fresh uniform draws: its greedy action is a uniformly random one."""

    def __init__(self, shape: tuple[int, int], rng: np.random.Generator) -> None:
        self.shape = shape
        self._rng = rng

    def __getitem__(self, s: int) -> NDArray[np.float64]:
        return self._rng.random(self.shape[1])


def _eq7_leader_q(mdp: LeaderTables, cache_dir: Path | None) -> NDArray[np.float64]:
    """Return the leader Q trained with eq. (7) like the live eq. (8) leader, cached."""
    def compute() -> NDArray[np.float64]:
        solution = leader_solution(mdp, DEFAULT_GAMMA)
        assert solution.q is not None
        config = LearnerConfig(alpha=LEADER_LEARNING_RATE, gamma=DEFAULT_GAMMA, rule='eq7',
                               epsilon=EpsilonSchedule(start=0.2, end=0.05,
                                                       decay_steps=LEADER_TRAINING_STEPS))
        return train_batch(mdp, config, n_envs=LEADER_TRAINING_ENVS,
                           n_steps=LEADER_TRAINING_STEPS, rng=np.random.default_rng(0),
                           q_init=solution.q).q

    key = hashlib.sha256(repr((
        CACHE_REVISION, 'eq7', mdp.n_agents, mdp.n_partitions, mdp.n_goals, mdp.params,
        DEFAULT_GAMMA, LEADER_TRAINING_STEPS, LEADER_TRAINING_ENVS,
        LEADER_LEARNING_RATE, *lumped_key(mdp))).encode()).hexdigest()[:16]
    path = None if cache_dir is None else cache_dir / f'leader-eq7-{key}.npy'
    return cached_array(path, compute, (mdp.n_states, mdp.n_actions))[0]


@dataclass
class Tables:
    """The solved tables policies share; each computed on first use (and cached on disk)."""

    building: Building
    cache_dir: Path | None

    def __post_init__(self) -> None:
        """Build the member model; solve nothing yet (the leader model on first use)."""
        self.member_mdp = MemberMDP(self.building)
        self._member: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._leader: LeaderTables | None = None

    @property
    def leader_mdp(self) -> LeaderTables:
        """
        Return the live team's leader model (the paper's plus goal cover), as the leader node's.

        :raises LeaderModelTooLarge: if the building's exact leader MDP is too large; the
            policies that need no leader model (``greedy``) still run.
        """
        if self._leader is None:
            self._leader = team_leader_mdp(self.building)
        return self._leader

    def check_sizes(self, leader: bool, members: bool) -> None:
        """
        Refuse the leader or the member model if too large, before either is solved.

        :param leader: check the leader model (building it allocates nothing state-sized).
        :param members: check the member model.
        :raises LeaderModelTooLarge: as :attr:`leader_mdp`.
        :raises MemberModelTooLarge: as ``MemberMDP.check_size``.
        """
        if leader:
            self.leader_mdp  # built for its refusal; solved later, by the leader's policy
        if members:
            self.member_mdp.check_size()

    def member(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """
        Return the member MDP's (Q, V) at the live discount.

        :raises MemberModelTooLarge: for partitions too large for the member model.
        """
        if self._member is None:
            values, _ = member_values(self.member_mdp, DEFAULT_GAMMA, cache_dir=self.cache_dir)
            self._member = (np.ascontiguousarray(self.member_mdp.q_backup(values, DEFAULT_GAMMA)),
                            values)
        return self._member


def split_policy(name: str) -> tuple[str, str]:
    """
    Return (the leader's policy, the members' policy) of a team policy's name.

    :param name: one of :data:`POLICIES` (leader and members alike), or
        ``LEADER/MEMBERS`` with each one of them.
    :raises ValueError: for any other name.
    """
    parts = name.split(MIXED)
    if len(parts) == 1 and name in POLICIES:
        return name, name
    if len(parts) == 2 and all(part in POLICIES for part in parts):
        return parts[0], parts[1]
    raise ValueError(f'team policy must be one of {", ".join(POLICIES)}, or LEADER{MIXED}MEMBERS '
                     f'with each one of them (e.g. proposed{MIXED}greedy), got {name!r}')


def prepare(name: str, tables: Tables, knowledge_ttl_s: float = DEFAULT_KNOWLEDGE_TTL_S,
            stay_period_s: float = DEFAULT_STAY_PERIOD_S,
            member_epsilon: float = MEMBER_EPSILON, keep_tables: bool = False,
            member_learning_rate: float = MEMBER_ALPHA) -> TeamPolicy:
    """
    Solve or load what a team policy needs; return its mission factories.

    The leader and the members are prepared apart, each with only the tables it reads,
    so a mixed team needs the leader model only for a leader that plans: ``greedy/mdp``
    runs on a team too large for the leader MDP (the frontier leader reads no table).

    :param name: one of :data:`POLICIES`, or ``LEADER/MEMBERS`` (:func:`split_policy`):
        the leader of one with the members of another, each as in its own policy.
    :param tables: the building's shared tables (and cache folder).
    :param knowledge_ttl_s: members' block knowledge lifetime [s, sim time].
    :param stay_period_s: how long a member's Stay lasts [s, sim time] (member.yaml
        ``stay_period``).
    :param member_epsilon: the learning members' exploration (``q_learning``,
        ``proposed``; member.yaml ``epsilon``); the planned and baseline members do not
        explore. 0 keeps the online updates and takes the table's move every step.
    :param keep_tables: each robot of a learning team (``q_learning``, ``proposed``)
        keeps its learner from one mission the policy makes to the next, so later
        missions start from the rows earlier ones wrote (learning over missions, as the
        live team's cache); the others learn nothing, so it changes nothing for them.
    :param member_learning_rate: the learning members' alpha of eq. (7) and (8) (member.yaml
        ``learning_rate``).
    :raises ValueError: for an unknown name, ``member_epsilon`` outside [0, 1], or
        ``member_learning_rate`` outside (0, 1].
    :raises LeaderModelTooLarge: for a leader with tables (``mdp``, ``q_learning``,
        ``proposed``) of a team too large for the leader MDP even lumped.
    :raises MemberModelTooLarge: for members with tables (``mdp``, ``q_learning``,
        ``proposed``) on a building whose partitions are too large.
    """
    leader, members = split_policy(name)
    if not 0.0 <= member_epsilon <= 1.0:
        raise ValueError(f'member_epsilon must be in [0, 1], got {member_epsilon!r}')
    if not 0.0 < member_learning_rate <= 1.0:
        raise ValueError(f'member_learning_rate must be in (0, 1], got {member_learning_rate!r}')
    start = time.perf_counter()
    tables.check_sizes(leader not in BASELINES, members not in BASELINES)
    make_leader = _leader_part(leader, tables)
    make_member = _member_part(members, tables, knowledge_ttl_s, stay_period_s,
                               LearnerConfig(alpha=member_learning_rate, gamma=DEFAULT_GAMMA,
                                             epsilon=EpsilonSchedule(start=0.0, decay_steps=0,
                                                                     end=member_epsilon)),
                               keep_tables)
    return TeamPolicy(name, make_leader, make_member, time.perf_counter() - start, keep_tables)


def _leader_part(name: str, tables: Tables) -> MakeLeader:
    """Return the leader factory of policy ``name`` (:func:`prepare`)."""
    building, cache = tables.building, tables.cache_dir
    if name == 'random':
        # Random rows need only the actions and the state's encoding, no tables: a model
        # of any size (nothing state-sized is allocated).
        numbering = LeaderModel.for_building(building)
        shape = (numbering.n_states, numbering.n_actions)

        def random_leader(rng: np.random.Generator) -> Leader:
            rows = _RandomRows(shape, rng)
            return LeaderPolicy(numbering, rows, DWELL_S)  # type: ignore[arg-type]
        return random_leader
    if name == 'greedy':
        return lambda rng: GreedyLeader(building, DWELL_S)
    leader_mdp = tables.leader_mdp
    belief = GoalBelief(building, SensorModel.load().survivor_miss_rate(
        TeamConfig().min_confidence))
    transit = TransitRisk(building)
    if name == 'q_learning':
        live = LeaderPolicy(leader_mdp, _eq7_leader_q(leader_mdp, cache), DWELL_S,
                            belief=belief, transit=transit)
    else:
        live = leader_policy(leader_mdp, 'mdp' if name == 'mdp' else 'q_learning', DWELL_S,
                             cache_dir=cache, belief=belief, transit=transit)[0]
    return lambda rng: live.fresh()


def _member_part(name: str, tables: Tables, knowledge_ttl_s: float,
                 stay_period_s: float, learning: LearnerConfig, keep: bool) -> MakeMember:
    """
    Return the member factory of policy ``name`` (:func:`prepare`).

    ``learning`` holds the learning members' alpha, gamma and exploration; the rule is the
    policy's.
    """
    mdp = tables.member_mdp
    kind = {'random': RandomMember, 'greedy': GreedyMember}.get(name, MemberAgent)
    if kind is not MemberAgent or name == 'mdp':
        frozen = FrozenLearner(np.zeros((1, len(Move))) if kind is not MemberAgent
                               else tables.member()[0])

        def learner(robot: str) -> FrozenLearner | OverlayLearner:
            return frozen
    else:
        q, values = tables.member()
        rule = 'eq7' if name == 'q_learning' else 'eq8'
        config = replace(learning, rule=rule)
        kept: dict[str, OverlayLearner] = {}  # robot -> its learner over missions (keep)

        def learner(robot: str) -> FrozenLearner | OverlayLearner:
            if keep and robot in kept:
                return kept[robot]
            made = OverlayLearner(q, config, values if rule == 'eq8' else None)
            if keep:
                kept[robot] = made
            return made

    def make_member(robot: Robot, rng: np.random.Generator) -> MemberAgent:
        # The baselines keep the paper's member knowledge (their own frames of the current
        # partition); the planned and learned teams remember and share fire (member_agent).
        return kind(mdp, robot.start, learner(robot.name), HealthMonitor(HealthConfig()),
                    rng, knowledge_ttl_s=knowledge_ttl_s, stay_period_s=stay_period_s,
                    shares_reports=kind is MemberAgent, name=robot.name)
    return make_member
