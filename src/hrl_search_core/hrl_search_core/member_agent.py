"""
The member robot's decisions: one MDP step per block, from a camera frame to the move.

Pure code for the member node and the headless missions. The caller hands the agent
the news as it arrives (:meth:`MemberAgent.battery`, :meth:`MemberAgent.order`,
:meth:`MemberAgent.team`) and where the robot reports it is
(:meth:`MemberAgent.located`: the block at whose centre its pose is), and, for a
camera frame when :meth:`MemberAgent.due` says a step is due, classifies it and calls
:meth:`MemberAgent.step`, which feeds the health monitor, folds the frame into the
member MDP state, applies the learner's update for the last move, and returns the next
move (Stay on standby, on a fault, or for a frame not to act on).

The loop (issue 11): frames may come at any rate (our sim's every 0.5 s, a real camera's
30 a second); the robot steps once per block. A move into another block is underway from
the step that chose it until the robot reports being in another block (its pose at that
block's centre): no step is due meanwhile, so no second move is sent, whatever the frame
rate; after ``move_timeout_s`` without an arrival (a lost command, a blocked robot) the
next frame is a step again, from the block the robot last reported. Stay (or a move into
a wall) keeps the robot where it is and lasts ``stay_period_s``: the paper's time step is
one action, and our sim's, one frame period (0.5 s). News that changes the robot's MDP
state (an order, a companion entering or leaving its partition) ends a Stay at once. The
agent never moves itself: its block is the one the robot reports (dead reckoning from its
own moves was right only in lockstep with our sim, and wrong for a member restarted
while its robot is elsewhere).

Over 600 lines: the state, the step, its timing and its ways round fire are one robot's
decisions, and the docstrings of their paper readings are most of it.

Revisit (issue 10): the world changes while a robot searches (fire spreads), so what a
robot knows of a block ages. A friendly block last seen more than ``knowledge_ttl_s``
ago (sim seconds) counts as unknown again, and its partition as unexplored (``ps = 0``),
so the MDP's exploration reward (r1) sends the robot to look again. Hazardous knowledge
does not age: in this world fire never goes out. The default, 60 s, is about one sweep
of a seven-block partition at 8 s a move: fresh enough that a block next to a fire
(1 - 0.99**60, about 45% to have caught) is looked at again before it is trusted.

Shared reports (issue 10, the team's extension beyond the paper, ``shares_reports``;
``docs/team.md``): a member is told its companions' block classifications
(:meth:`MemberAgent.heard`, the other members' ``block_status`` reports). A burning block
is remembered for good, wherever it is (fire never goes out), and fills ``Bc`` whenever
the robot is in its partition; a friendly one fills an unknown ``Bc`` entry of the current
partition and ages like the robot's own. The first frame in a new block is a *look*: it is
reported and learned from (the update of the move that got there), and answered with
Stay; the move out is chosen at the next step (a Stay period later), when the
companions' reports of the same instant have been heard (their frames of one stamp are
stepped concurrently, each in its own process). A look that shows fire is answered with
the move out at once (up to one world step less in the fire). Why: in the headless missions of the
paper building most robots were lost in a block a companion had just seen burning, or
driving to an assignment through fire (``docs/results.md``).

A new order (one that changes the assignment or standby) is looked at too: the next frame
is reported with Stay, so that an order the leader's next decision replaces half a second
later (its first orders: the rule-initial order, then the policy's) does not start an 8 s
move the wrong way, and so that members ordered at one decision hear each other's claims.

Claims (with shared reports; :class:`Claim`, :meth:`MemberAgent.claimed`): each report
names the block the robot drives into next: the move sent with the frame (underway), or at
a look the move it means to take at its next step. A member does not enter a block a
companion claimed with precedence over it (a move underway always; else the earlier
claim; claims of one instant, which neither made knowing the other's, go to the first
robot name), unless it knows the block friendly: the table chooses among its other
moves; the route to an assignment goes round it by a way clear of known fire, else waits;
a robot leaving fire takes an exit nobody claimed if it can. A claim ends with the
claimer's next report, or ``move_timeout_s`` after it (a claimer destroyed on its way).
Why: members of a partition decide at the same instants (their looks end together) and
often drove into the same unknown block, the second learning nothing the first would not
have told it (``docs/team.md``).

Fire in the way (with shared reports; :meth:`MemberAgent.allowed_moves`): the route to an
assigned partition avoids blocks known to burn where another route exists, and an
exploring (epsilon) move never enters one. The table's own move does not either while an
unsearched (unknown) block of the partition can be reached without fire; when none can,
it may cross (the search needs those blocks, and the member MDP weighs the risk). A robot
in a burning block leaves it for a block not known to burn, through a door out of its
partition when no such block of the partition is next to it and the partition can be
reached again without fire; one on standby by order does too (then stays), where the
paper's standby robot would stay in the fire. And a member whose partition's unsearched
blocks lie beyond fire, reachable only through another partition, goes round to the
nearest of them (a *detour*, :attr:`MemberAgent.detour`). Why: in comb.yaml, whose room
row a fire splits, about a third of the robots lost had entered a block they knew to
burn, sent by the table to the unsearched rooms beyond it (``docs/results.md``); a rule
that only kept them out left robots idle at the fire while the rooms beyond went
unsearched.

Goals and orders: a survivor achieves one goal per block however often it is seen
(:attr:`MemberAgent.survivors_seen`, as the leader's ``Team`` counts it), and a member
in its assigned partition chooses among the moves that keep it there (reward
(6)'s r2 pays for leaving a partition a companion shares; the leader's order overrules
it, ``docs/team.md``).

Destruction (our reading; :meth:`MemberAgent.destroyed`): the member MDP's fault (``f``,
Fig. 4) comes from the status of the block a move leads to, and is absorbing. A robot the
fire destroys is that fault at its worst, and the news of it is the last the member gets:
it makes no more steps, so no update of eq. (7) or (8) would ever carry it. The last action
that left the robot in the block it was destroyed in (the move into it, or a later Stay)
learns that outcome: the reward of its state with ``f = 1``, then that state's value.
Why: without it only the robots that survive fire teach their tables, at the price r4 of
one hazardous block, and a table kept over missions loses the model's fear of fire (yard,
``docs/results.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from dataclasses import replace
import math
from typing import Iterator, Protocol

from hrl_search_core.building import BlockId, route_into, shortest_paths
from hrl_search_core.mdp import tie_floor
from hrl_search_core.member import MemberMDP
from hrl_search_core.member import MemberState
from hrl_search_core.member_health import HealthMonitor
from hrl_search_core.vocabulary import BlockStatus, Move
import numpy as np
from numpy.typing import NDArray

STAY = int(Move.STAY) - 1
"""Action index of Stay (paper's action 5)."""
DEFAULT_KNOWLEDGE_TTL_S = 60.0
"""Sim time after which a friendly block counts as unknown again [s] (module docstring)."""
DEFAULT_STAY_PERIOD_S = 0.3
"""How long a Stay step lasts [s, sim time]: under our sim's 0.5 s frame period with room
for the jitter of a loaded machine, so each of its frames after a Stay is a step."""
DEFAULT_MOVE_TIMEOUT_S = 30.0
"""A move not reported done after this long is given up [s, sim time]; our sim's take 8 s."""


def preferred_action(q_values: NDArray[np.float64]) -> int:
    """
    Return the greedy action, preferring Stay, then the lowest index, among ties.

    Reward (6) pays nothing for moving, so many actions tie exactly (a move
    into a wall and Stay, or two friendly blocks); the robot then stays, the
    cheapest action. Ties as in :func:`~hrl_search_core.mdp.tie_floor`.

    :param q_values: Q(s, .), shape (5,).
    :return: action index 0..4.
    """
    q = np.asarray(q_values, dtype=np.float64)
    tied = np.flatnonzero(q >= tie_floor(np.asarray(q.max())))
    return STAY if STAY in tied else int(tied[0])


@dataclass(frozen=True)
class MemberObservation:
    """What the member node knows after a camera frame and the latest messages; None = no news."""

    block_status: int | None = None
    """Camera class of the current block: 0 unknown, 1 friendly, 2 hazardous."""
    survivor_seen: bool = False
    """True when the camera saw a survivor in the current block (a goal achieved)."""
    energy_fraction: float | None = None
    """Remaining charge [0, 1], from ``sensor_msgs/BatteryState.percentage``."""
    fault: bool | None = None
    """The robot's own fault diagnosis."""
    companion_partitions: tuple[int, ...] | None = None
    """Partitions (1-based) of the other working members, from the leader's team state."""
    assignment: int | None = None
    """Partition assigned by the leader, 1-based; 0 = none."""


@dataclass(frozen=True)
class Frame:
    """One classified camera frame (the classifier's result, without its scores)."""

    status: int
    """Block status the frame shows: 1 friendly, 2 hazardous."""
    survivor_seen: bool
    """True when a survivor is in view."""
    confidence: float
    """Confidence of the classification [0, 1]."""
    quality: float = 1.0
    """Frame quality: near 0 for black or noise frames [0, 1]."""


@dataclass(frozen=True)
class Claim:
    """The block a robot will drive into next, as it reports it (module docstring: claims)."""

    block: BlockId
    """(partition, block) it drives into."""
    underway: bool
    """True: the move was sent with the frame reported; False: meant for its next step."""


@dataclass(frozen=True)
class StepOutcome:
    """What one :meth:`MemberAgent.step` decided."""

    move: Move
    """The move to send (Stay included: every step is sent)."""
    report: bool
    """True when the frame was acted on: the caller reports it as the block's status."""
    block: BlockId
    """The block the frame showed (the robot's block before the move)."""
    claim: Claim | None = None
    """The block the robot will drive into next, reported with the frame (module docstring:
    claims): the move's, or at a look the one it means to take; None when it stays."""


class Table(Protocol):
    """Rows of a Q-table by state index (an array, or a copy-on-write view of one)."""

    def __getitem__(self, s: int, /) -> NDArray[np.float64]:
        """Return Q(s, .), shape (5,)."""
        ...


class Learner(Protocol):
    """What the agent needs of its learner (``learners.QLearner`` is one)."""

    @property
    def q(self) -> Table:
        """Return the Q-table the moves are chosen from."""
        ...

    @property
    def epsilon(self) -> float:
        """Return the exploration probability now."""
        ...

    def update(self, s: int, a: int, r: float, s_next: int, terminated: bool = False) -> float:
        """Apply one eq. (7) or eq. (8) update; return the TD error."""
        ...


class MemberAgent:
    """
    One robot's member MDP state, kept up to date from observations, and its moves.

    :param mdp: the member MDP of the building.
    :param start: the robot's start block ``(partition, block)``.
    :param learner: the robot's Q-learner; needed by :meth:`step`.
    :param health: the robot's self-diagnosis; needed by :meth:`step`.
    :param rng: source of exploration; needed by :meth:`step` when epsilon > 0.
    :param min_confidence: frames classified below this confidence are not acted on [0, 1].
    :param knowledge_ttl_s: a friendly block seen longer ago than this is unknown again
        [s, sim time]; ``math.inf`` never forgets.
    :param stay_period_s: how long a Stay step lasts [s, sim time].
    :param move_timeout_s: a move not reported done after this long is given up
        [s, sim time].
    :param shares_reports: True (the live team): companions' reports are heard, fire is
        remembered and kept out of the way, and a new block is looked at before moving on
        (module docstring: shared reports); False: the paper's member, whose ``Bc`` holds
        only its own frames of the current partition (the benchmark's baselines).
    :param name: the robot's name: claims of one instant go to the first name (claims).
    """

    def __init__(self, mdp: MemberMDP, start: BlockId, learner: Learner | None = None,
                 health: HealthMonitor | None = None, rng: np.random.Generator | None = None,
                 min_confidence: float = 0.5,
                 knowledge_ttl_s: float = DEFAULT_KNOWLEDGE_TTL_S,
                 stay_period_s: float = DEFAULT_STAY_PERIOD_S,
                 move_timeout_s: float = DEFAULT_MOVE_TIMEOUT_S,
                 shares_reports: bool = True, name: str = '') -> None:
        """Start with nothing known, full energy, no companion (``MemberMDP.initial_state``)."""
        for setting, value in (('knowledge_ttl_s', knowledge_ttl_s),
                               ('stay_period_s', stay_period_s),
                               ('move_timeout_s', move_timeout_s)):
            if not value > 0.0:
                raise ValueError(f'{setting} must be > 0, got {value}')
        self.mdp = mdp
        self.state: MemberState = mdp.initial_state(start)
        self.assignment = 0
        """Partition the leader assigned (0 = none)."""
        self.standby = True
        """True until the leader's first order, and while on standby by order."""
        self.learner = learner
        self.health = health
        self.rng = rng
        self.min_confidence = min_confidence
        self.knowledge_ttl_s = knowledge_ttl_s
        self.stay_period_s = stay_period_s
        self.move_timeout_s = move_timeout_s
        self.shares_reports = shares_reports
        self.name = name
        self._claims: dict[str, tuple[Claim, float]] = {}
        """Companion -> (its claim, sim time of the frame it came with) (claims)."""
        self._intent_s: float | None = None
        """Sim time of the look whose intent this robot claimed, until its next step."""
        self._rank_s = math.inf
        """Sim time this step's claim ranks at (the look's intent, else the step's)."""
        self.target: BlockId | None = None
        """The block of the move underway, until the robot reports another block; else None."""
        self._stepped_s = -math.inf
        """Sim time of the last step [s]."""
        self._news = False
        """True when news changed the state since the last step (it ends a Stay)."""
        self._companions: tuple[int, ...] = ()
        """The other working members' partitions, as last reported (``cs`` follows them)."""
        self._seen_at: dict[int, float] = {}
        """Block (of the current partition) -> sim time its status was last observed [s]."""
        self._previous: tuple[int, int] | None = None
        """(state, action) of the last move, until the next frame gives its reward."""
        self._entry: tuple[int, int] | None = None
        """(state, action) of the last action that left the robot in its block (the move into
        it, or a later Stay; None at the start): a destruction there is its outcome."""
        self._look = False
        """True from an arrival in another block until the frame that looks at it."""
        self.hazards: set[BlockId] = set()
        """Blocks known to burn, seen by this robot or reported by a companion (kept for good)."""
        self.survivors_seen: set[BlockId] = set()
        """Blocks where this robot saw a survivor: each achieved one goal (goals by place)."""
        self.detour: BlockId | None = None
        """The unsearched block of its partition the robot is going round fire to, else None."""
        self.energy = math.nan
        """The charge steps decide on [0, 1], NaN before the first reading (:meth:`battery`)."""

    # -- news as it arrives ----------------------------------------------------------------

    def battery(self, fraction: float) -> None:
        """
        Record the charge the next steps decide on, a fraction of full charge [0, 1].

        The health monitor (low fuel, told in heartbeats) takes the same readings from the
        caller, at once; a step uses the reading given here, which the live member gives
        when the reading's stamp is due (``hrl_search_core.inbox``).
        """
        self.energy = float(fraction)

    def order(self, partition: int, standby: bool) -> None:
        """Record a leader's order: search ``partition`` (1-based), or stand by."""
        before = (self.standby, self.assignment)
        self.standby = standby
        self.observe(MemberObservation(assignment=0 if standby else partition))
        changed = (self.standby, self.assignment) != before
        self._news |= changed
        self._look |= changed and self.shares_reports

    def team(self, companion_partitions: tuple[int, ...]) -> None:
        """Record the partitions (1-based) of the other working members."""
        before = self.state.companion
        self._companions = tuple(companion_partitions)
        self.observe(MemberObservation(companion_partitions=self._companions))
        self._news |= self.state.companion != before

    def heard(self, block: BlockId, status: BlockStatus, now_s: float, robot: str = '',
              claim: Claim | None = None) -> None:
        """
        Record a companion's report of a block (module docstring: shared reports, claims).

        Ignored without ``shares_reports``.

        :param block: (partition, block) the companion classified.
        :param status: its class; unknown is ignored.
        :param now_s: sim time of the companion's frame [s].
        :param robot: the companion's name; its claim replaces its last one ('' = no claim
            is kept).
        :param claim: the block the companion drives into next, None for none.
        :raises KeyError: if the building has no such block.
        """
        if block not in self.mdp.building.cells:
            raise KeyError(f'no block {block} in building {self.mdp.building.name!r}')
        if not self.shares_reports:
            return
        if robot:
            if claim is None:
                self._claims.pop(robot, None)
            else:
                self._claims[robot] = (claim, now_s)
        if status == BlockStatus.HAZARDOUS:
            self.hazards.add(block)
        if block[0] != self.state.partition or status == BlockStatus.UNKNOWN:
            return
        known = self.state.block_status[block[1] - 1]
        if status == BlockStatus.FRIENDLY:
            if known != BlockStatus.UNKNOWN:
                return
            self._seen_at[block[1]] = now_s
        before = self.state
        status_now = list(before.block_status)
        status_now[block[1] - 1] = int(status)
        self.state = replace(before, block_status=tuple(status_now))
        self.observe(MemberObservation())
        self._news |= self.state != before

    def located(self, block: BlockId) -> bool:
        """
        Record the block the robot reports it is in (its pose at that block's centre).

        Entering another partition forgets Bc and ps (Fig. 3: the robot crossed a door);
        the block entered stays unknown until a frame classifies it. A report of a block
        other than the one the robot was in ends the move underway (at its target, or
        wherever the robot stopped).

        :param block: (partition, block) of the report.
        :return: True if the report ended a move.
        :raises KeyError: if the building has no such block.
        """
        if block not in self.mdp.building.cells:
            raise KeyError(f'no block {block} in building {self.mdp.building.name!r}')
        if block == self.position:
            return False
        self._entry = self._previous
        s = self.state
        if block[0] != s.partition:
            known = tuple(BlockStatus.HAZARDOUS if (block[0], b) in self.hazards
                          else BlockStatus(v)
                          for b, v in enumerate(self.mdp.entry_status(block[0]), 1))
            s = replace(s, partition_explored=0, block_status=known)
            self._seen_at.clear()
        self.state = replace(s, partition=block[0], block=block[1])
        self.observe(MemberObservation(companion_partitions=self._companions))
        ended, self.target = self.target is not None, None
        self._look = self.shares_reports
        return ended

    def destroyed(self) -> float | None:
        """
        Record the robot's destruction, once (module docstring: destruction).

        The last action that left the robot in its block (the move into it, or a later
        Stay) gets one more update: the reward of the state with ``f = 1``, that state
        the next (its row, or V, for the value after). A move underway out of the block
        learns nothing (it did not leave the robot there), nor does a robot that has not
        acted in its start block. The agent makes no step after this.

        :return: the update's TD error, None when there was nothing to learn.
        """
        entry, self._entry, self._previous = self._entry, None, None
        faulted = self.observe(MemberObservation(fault=True))
        if entry is None or self.learner is None:
            return None
        return self.learner.update(*entry, self.mdp.state_reward(self.state), faulted)

    # -- the step --------------------------------------------------------------------------

    def due(self, now_s: float) -> bool:
        """
        Return True when a frame at ``now_s`` should be a step (module docstring: the loop).

        :param now_s: sim time of the frame [s].
        """
        since = now_s - self._stepped_s
        if self.target is not None:
            return since >= self.move_timeout_s
        return self._news or since >= self.stay_period_s

    def step(self, frame: Frame, now_s: float) -> StepOutcome:
        """
        Act on one classified frame of the robot's current block; return the move.

        A frame that is unusable (low quality) or not confident enough is answered with
        Stay and not reported. Otherwise the frame is folded into the state, the learner
        updates the last move's (s, a) with this state's reward (6), and on standby (unless
        its block is known to burn: then it leaves by :meth:`choose_move`'s way out) or a
        diagnosed fault the robot stays; else it moves by :meth:`choose_move`. A move into
        another block is then underway (:attr:`target`) until :meth:`located` reports
        another block.

        :param frame: the classification of the frame.
        :param now_s: sim time of the frame [s].
        :return: the move, whether to report the frame, and the block it showed.
        :raises ValueError: if the agent was built without a learner or health monitor.
        """
        if self.learner is None or self.health is None:
            raise ValueError('MemberAgent.step needs a learner and a health monitor')
        block = self.position
        self._stepped_s, self._news, self.target = now_s, False, None
        usable = self.health.frame(now_s, frame.quality)
        if not usable or frame.confidence < self.min_confidence:
            return StepOutcome(Move.STAY, False, block)
        self.forget_stale(now_s)
        energy = self.energy
        state = self.observe(MemberObservation(
            block_status=frame.status, survivor_seen=frame.survivor_seen,
            energy_fraction=None if math.isnan(energy) else energy,
            fault=self.health.faulty))
        self._seen_at[self.state.block] = now_s
        if frame.status == BlockStatus.HAZARDOUS and self.shares_reports:
            self.hazards.add(block)
        if self._previous is not None:
            self.learner.update(*self._previous, self.mdp.state_reward(self.state), state)
        self._previous = None
        look, self._look = self._look, False
        intent_s, self._intent_s = self._intent_s, None
        self._rank_s = now_s if intent_s is None else intent_s
        if look and frame.status != BlockStatus.HAZARDOUS:
            # Reported; the companions hear it before anyone moves on. In fire, no wait:
            # every world step there may destroy the robot.
            intent = self._intent()
            if intent is not None:
                self._intent_s = now_s
            return StepOutcome(Move.STAY, True, block,
                               None if intent is None else Claim(intent, False))
        if self.health.faulty or (self.standby and not (self.shares_reports
                                                        and block in self.hazards)):
            return StepOutcome(Move.STAY, True, block)
        move = self.choose_move()
        dest = self.mdp.building.move(block, move)
        self.target = dest if dest != block else None
        self._previous = (state, int(move) - 1)
        if self.target is None:
            self._entry = self._previous
        return StepOutcome(move, True, block,
                           None if self.target is None else Claim(self.target, True))

    def _intent(self) -> BlockId | None:
        """Return the block the robot would drive into next, as things stand (no exploring)."""
        if self.health is None or self.health.faulty or self.standby or self.learner is None:
            return None
        detour = self.detour  # the step that moves sets the detour, not this look
        dest = self.mdp.building.move(self.position, self.select_move(self.learner.q))
        self.detour = detour
        return None if dest == self.position else dest

    def claimed(self, now_s: float) -> set[BlockId]:
        """
        Return the blocks companions claimed with precedence over this step (claims).

        :param now_s: sim time now [s]: claims older than ``move_timeout_s`` have lapsed.
        """
        mine = self._rank_s
        return {claim.block for robot, (claim, at) in self._claims.items()
                if now_s - at <= self.move_timeout_s
                and (claim.underway or at < mine or (at == mine and robot < self.name))}

    def choose_move(self) -> Move:
        """Return the next move of a working robot (the learner's Q-table, epsilon-greedy)."""
        assert self.learner is not None
        return self.select_move(self.learner.q, self.learner.epsilon, self.rng)

    def forget_stale(self, now_s: float) -> None:
        """
        Make friendly blocks seen longer than ``knowledge_ttl_s`` ago unknown again.

        The partition then counts as unexplored (``ps = 0``) until every block is known
        again. Hazardous blocks do not age (fire never goes out).

        :param now_s: sim time now [s].
        """
        s = self.state
        friendly = BlockStatus.FRIENDLY
        stale = {b for b, seen in self._seen_at.items()
                 if now_s - seen > self.knowledge_ttl_s and s.block_status[b - 1] == friendly}
        if not stale:
            return
        for b in stale:
            del self._seen_at[b]
        status = tuple(BlockStatus.UNKNOWN if b in stale else v
                       for b, v in enumerate(s.block_status, 1))
        self.state = replace(s, block_status=status, partition_explored=0)

    @property
    def position(self) -> BlockId:
        """Return the block the robot is in, ``(partition, block)``."""
        return (self.state.partition, self.state.block)

    @property
    def index(self) -> int:
        """Return the encoded member state (row of the Q-table)."""
        return self.mdp.encode(self.state)

    def energy_level(self, fraction: float) -> int:
        """
        Return the discrete energy level of a charge fraction.

        :param fraction: charge [0, 1]; clipped.
        :return: ``floor(fraction * (y+1))`` capped at y (0 = low, y = full).
        """
        levels = self.mdp.levels
        return min(int(min(max(fraction, 0.0), 1.0) * levels), levels - 1)

    def observe(self, obs: MemberObservation) -> int:
        """
        Fold one observation into the state.

        The companion status ``cs`` is the robot's own partition when any
        companion shares it (r2 of eq. 6 only asks whether cp == cs), else the
        lowest partition holding a companion, else 0.

        :param obs: the news; None fields keep the current value.
        :return: the encoded state after the observation.
        """
        s = self.state
        status = list(s.block_status)
        if obs.block_status is not None:
            status[s.block - 1] = int(obs.block_status)
        goals = list(s.goals)
        here = (s.partition, s.block)
        if obs.survivor_seen and 0 in goals and here not in self.survivors_seen:
            # One survivor per block: the frames after the first, and a later visit, see
            # the same one (as the leader's Team counts it once).
            self.survivors_seen.add(here)
            likely = self.mdp.goal_likelihood[:, s.partition - 1, s.block - 1]
            open_goals = [k for k, g in enumerate(goals) if not g]
            goals[max(open_goals, key=lambda k: (likely[k], -k))] = 1
        energy = s.energy if obs.energy_fraction is None else self.energy_level(
            obs.energy_fraction)
        fault = s.fault if obs.fault is None else int(obs.fault)
        companion = s.companion
        if obs.companion_partitions is not None:
            others = sorted({p for p in obs.companion_partitions if p > 0})
            companion = s.partition if s.partition in others else (others[0] if others else 0)
        if obs.assignment is not None:
            self.assignment = int(obs.assignment)
        explored = int(s.partition_explored or all(b != BlockStatus.UNKNOWN for b in status))
        self.state = replace(s, partition_explored=explored, goals=tuple(goals), energy=energy,
                             companion=companion, block_status=tuple(status), fault=fault)
        return self.index

    def paths(self, avoid: set[BlockId] | frozenset[BlockId] = frozenset(),
              within: bool = False) -> Iterator[tuple[BlockId, Move]]:
        """
        Yield the blocks reachable from the robot's, nearest first, with each one's first move.

        :param avoid: blocks no path enters.
        :param within: True: paths inside the robot's partition only.
        :return: ``(block, first move of a shortest path to it)``, breadth first.
        """
        for block, move, _ in shortest_paths(self.mdp.building, self.position, avoid, within):
            yield block, move

    def route_to(self, partition: int, avoid: set[BlockId] | frozenset[BlockId] = frozenset()
                 ) -> Move | None:
        """
        Return the first move of a shortest path into ``partition``, or None if already there.

        :param partition: target partition, 1-based.
        :param avoid: blocks to keep out of (known fire): the shortest path through none of
            them, else (no such path) the shortest path
            (:func:`~hrl_search_core.building.route_into`).
        :return: the move, or None when in the partition or when no path exists.
        """
        route = route_into(self.mdp.building, self.position, partition, avoid)
        return None if route is None else route[0]

    def _route_clear_of_claims(self) -> Move | None:
        """
        Return the first move towards the assignment, round companions' claimed blocks.

        The shortest route clear of known fire and claimed blocks; else, when the route
        clear of fire starts into a claimed block, Stay (out of fire: the claimer reports
        that block within a move); else the route of :meth:`route_to`.
        """
        claimed = self.claimed(self._stepped_s) - {self.position}
        if claimed:
            keep_out = self.hazards | claimed
            route = route_into(self.mdp.building, self.position, self.assignment, keep_out)
            if route is not None and not set(route[1]) & keep_out:
                return route[0]
            route = route_into(self.mdp.building, self.position, self.assignment, self.hazards)
            if (route is not None and route[1][0] in claimed
                    and self.position not in self.hazards):
                return Move.STAY
        return self.route_to(self.assignment, self.hazards)

    def select_move(self, q_table: Table, epsilon: float = 0.0,
                    rng: np.random.Generator | None = None) -> Move:
        """
        Pick the next move: head for the assigned partition, else follow the Q-table.

        The table (and an exploring draw) chooses among :meth:`allowed_moves`; with
        ``shares_reports`` a member whose partition's unsearched blocks lie beyond known
        fire goes around it (module docstring: fire in the way).

        :param q_table: Q, shape (S, 5) (or any array indexable by the state index).
        :param epsilon: chance of a random action (exploration), uniform over the allowed
            moves that do not enter a block known to burn; needs ``rng``.
        :param rng: source of randomness for exploration.
        :return: the move (paper's action = ``int(move)``).
        :raises ValueError: if ``epsilon > 0`` and no ``rng`` is given.
        """
        if self.assignment:
            toward = self._detour_move() if self.shares_reports else None
            if toward is None:
                toward = self._route_clear_of_claims()
            if toward is not None:
                return toward
        here = self.position
        allowed = self.allowed_moves()
        if epsilon > 0.0:
            if rng is None:
                raise ValueError('epsilon-greedy selection needs an rng')
            if rng.random() < epsilon:
                building = self.mdp.building
                safe = [move for move in allowed if building.move(here, move) == here
                        or building.move(here, move) not in self.hazards] or allowed
                return safe[int(rng.integers(len(safe)))]
        q_values = np.full(len(Move), -np.inf)
        choices = [int(move) - 1 for move in allowed]
        q_values[choices] = np.asarray(q_table[self.index], dtype=np.float64)[choices]
        return Move(preferred_action(q_values) + 1)

    def allowed_moves(self) -> list[Move]:
        """
        Return the moves the table may choose from here (module docstring: fire in the way).

        In its assigned partition a member searches it: a move through one of its doors is
        no choice (the MDP's r2 pays for leaving a partition a companion shares, and two
        members the leader put in one partition drove out and back at its door). With
        ``shares_reports``, known fire is kept out of too: a robot in a burning block
        leaves it for a block not known to burn, of its partition if it can, else through
        a door if the partition can be reached again without fire; elsewhere no move
        enters a block known to burn while an unsearched block of the partition can be
        reached without fire (else the table may cross it), nor one a companion claimed with
        precedence unless it is known friendly (module docstring: claims).
        """
        building, here = self.mdp.building, self.position
        dest = {move: building.move(here, move) for move in Move}
        allowed = [move for move in Move
                   if not self.assignment or dest[move][0] == here[0]]
        if not self.shares_reports:
            return allowed
        claimed = self.claimed(self._stepped_s)
        if here in self.hazards:
            out = [move for move in Move if dest[move] != here
                   and dest[move] not in self.hazards]
            kept = [move for move in out if move in allowed]
            if kept:
                return [move for move in kept if dest[move] not in claimed] or kept
            # A door out only if the way back avoids fire (else the route to the
            # assignment brings the robot straight back through it).
            if out and any(block[0] == here[0] for block, _ in self.paths(self.hazards)):
                return [move for move in out if dest[move] not in claimed] or out
        safe = [move for move in allowed
                if dest[move] == here or dest[move] not in self.hazards]
        if len(safe) < len(allowed) and self._nearest_unknown(within=False) is None:
            safe = allowed
        status = self.state.block_status
        free = [move for move in safe if dest[move] == here or dest[move] not in claimed
                or (dest[move][0] == here[0]
                    and status[dest[move][1] - 1] == BlockStatus.FRIENDLY)]
        return free

    def _nearest_unknown(self, within: bool) -> BlockId | None:
        """
        Return the nearest unknown block of the robot's partition reachable without fire.

        :param within: True: by a path inside the partition; False: through any partition.
        :return: the block, or None if there is none.
        """
        partition, status = self.state.partition, self.state.block_status
        return next((block for block, _ in self.paths(self.hazards, within)
                     if block[0] == partition and status[block[1] - 1] == BlockStatus.UNKNOWN),
                    None)

    def _detour_move(self) -> Move | None:
        """
        Return the next move around known fire to an unsearched block, or None.

        In its assigned partition, out of fire, a member with no unknown block of the
        partition reachable inside it without fire, but one reachable through another
        partition, takes that way (the door rule cannot, and the route to the partition
        would bring it back to the nearest door); the detour ends at the block, at a new
        order, or when the block is known to burn.
        """
        here, goal = self.position, self.detour
        if goal is not None and (goal[0] != self.assignment or goal == here
                                 or goal in self.hazards):
            goal = None
        if goal is None and here[0] == self.assignment and here not in self.hazards:
            if self._nearest_unknown(within=True) is None:
                goal = self._nearest_unknown(within=False)
        self.detour = goal
        if goal is None:
            return None
        move = next((move for block, move in self.paths(self.hazards) if block == goal), None)
        if move is None:
            self.detour = None
        return move
