"""Unit tests of the live benchmark's bookkeeping and the load tool's building (no DDS)."""

from __future__ import annotations

from pathlib import Path

from hrl_search_core.building import load_building
from hrl_search_tools.leader_load import stop_times, write_building
from hrl_search_tools.live_bench import (
    false_standbys, headless_fire, LiveMission, percentile, ProbeRecord, repeated,
    summarise_live)

BUILDING = load_building()


def test_a_standby_is_false_unless_the_robot_was_destroyed_before_it() -> None:
    record = ProbeRecord(destroyed_at={'member_2': 10.0})
    record.standbys = [
        ('member_1', 32.5, 'rule-heartbeat'),   # alive: false
        ('member_2', 12.5, 'rule-heartbeat'),   # destroyed at 10 s: true
        ('member_2', 9.0, 'rule-heartbeat'),    # before its destruction: false
        ('member_3', 40.0, 'rule-low-fuel'),         # the robot's own report: not counted
        ('member_3', 41.0, 'rule-heartbeat')]   # killed by the bench: true
    assert false_standbys(record, {'member_3'}) == [
        ('member_1', 32.5, 'rule-heartbeat'), ('member_2', 9.0, 'rule-heartbeat')]


def test_percentile() -> None:
    assert percentile([], 0.5) is None
    assert percentile([1.0, 2.0, 3.0], 0.5) == 2.0
    assert percentile([float(i) for i in range(101)], 0.99) == 99.0


def mission(seed: int, found: int, lost: list[str], sim_s: float) -> LiveMission:
    record = ProbeRecord(energy={'member_1': 0.9, 'member_2': 0.8, 'member_3': 1.0},
                         orders={'rule-initial': 3, 'policy': 1},
                         frame_to_move_wall_ms=[10.0, 20.0, 30.0])
    record.standbys = [('member_1', 5.0, 'rule-heartbeat')]
    summary: dict[str, object] = {'survivors_found': found, 'survivors_total': 2,
                                  'sim_time_s': sim_s, 'robots_lost': lost,
                                  'exit_reason': 'all survivors found' if found == 2 else
                                  'all robots lost'}
    return LiveMission(seed, 7, summary, record, 60.0, 12.0, false_standbys(record, set()))


def test_live_figures_have_the_headless_fields_and_the_live_ones() -> None:
    figures = summarise_live(BUILDING, [mission(0, 2, [], 40.0),
                                        mission(1, 1, ['member_1', 'member_2', 'member_3'],
                                                90.0)], 12.0, keep_tables=False)
    assert figures['missions'] == 2
    assert figures['all_found_rate'] == 0.5
    low, high = figures['all_found_ci95']  # type: ignore[misc]
    assert low < 0.5 < high
    assert figures['survivors_found_mean'] == 1.5
    assert figures['time_to_all_s_median'] == 40.0  # only the mission that found all
    assert figures['robots_lost_mean'] == 1.5
    assert figures['energy_used_mean'] == 0.3
    assert figures['orders_by_source'] == {'policy': 0.25, 'rule-initial': 0.75}
    assert figures['decision_us_p50'] is None and figures['decision_us_reason']
    assert figures['false_standbys'] == 2
    assert figures['frame_to_move_ms_p50'] == 20.0
    assert figures['prepare_s'] == 12.0
    assert figures['exit_reasons'] == {'all robots lost': 1, 'all survivors found': 1}


def test_the_load_building_has_the_paper_plan_and_many_robots(tmp_path: Path) -> None:
    building = write_building(50, tmp_path / 'b.yaml')
    assert len(building.robots) == 50
    assert building.cells == BUILDING.cells and building.doors == BUILDING.doors
    assert building.hazards == ()
    assert {r.start for r in building.robots} == set(BUILDING.cells)


def test_stops_leave_time_to_detect_them() -> None:
    names = [f'member_{i}' for i in range(1, 51)]
    stops = stop_times(names, 3, 60.0, 2.5)
    assert len(set(stops)) == 3
    assert min(stops.values()) >= 1.0 + 60.0 / 5
    assert max(stops.values()) <= 1.0 + 60.0 - 2 * 2.5
    assert stop_times(names, 0, 60.0, 2.5) == {}


def test_the_headless_fire_is_the_seeds_and_starts_from_the_files() -> None:
    fire = headless_fire(BUILDING, 0, 300)
    assert {b for b, step in fire.items() if step == 0} == set(BUILDING.hazards)
    assert fire == headless_fire(BUILDING, 0, 300)
    assert len(fire) > len(BUILDING.hazards)  # 300 steps at 0.01 per neighbour spread it
    assert any(headless_fire(BUILDING, seed, 300) != fire for seed in (1, 2, 3))


def test_a_live_fire_is_compared_with_the_headless_one() -> None:
    m = mission(0, 2, [], 40.0)
    assert m.same_fire_as_headless(BUILDING) is None  # no truth heard
    fire = headless_fire(BUILDING, 0, 40)
    m.record.fire_steps = {b: 3 if step == 0 else step for b, step in fire.items()}
    m.record.last_step = 40
    assert m.same_fire_as_headless(BUILDING) is True
    m.record.fire_steps[(2, 7)] = 41
    assert m.same_fire_as_headless(BUILDING) is False


def test_a_seed_repeated_only_if_every_run_gave_the_same_events() -> None:
    def run(seed: int, events: list[str]) -> LiveMission:
        done = mission(seed, 2, [], 18.0)
        done.summary['events'] = events
        return done

    same = ['0.52 s: order member_1 partition 1 (rule-initial)', '9.32 s: member_1 in block 1.3']
    parted = same[:1] + ['9.32 s: member_1 in block 1.4']
    a_tick_later = ['0.56 s: order member_1 partition 1 (rule-initial)', same[1]]
    figures = repeated([run(0, same), run(1, same), run(0, a_tick_later), run(1, parted),
                        run(0, same), run(1, same)])
    assert figures == {'seeds': 2, 'runs_per_seed': 3, 'same_events': 1,
                       'time_difference_max_s': 0.04,
                       'differing_seeds': {'1': [same[1], parted[1]]}}
    shorter = repeated([run(0, same), run(0, same[:1])])
    assert shorter['same_events'] == 0
    assert shorter['differing_seeds'] == {'0': [same[1], '(ended)']}
