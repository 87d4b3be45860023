# Test building, kept out of every change's tuning (a holdout for the fire rules of
# 2026-12-15): two wings over a long hall (partitions 1 and 2, each 2 x 3) and the hall
# below them (partition 3, one row of six), doors between the wings and from each wing to
# an end of the hall; four robots, two survivors, goals given as a count (uniform). The
# fire of 3.3 cuts the hall in two; the one of 1.2 is beside member_1's start.
name: hall
grid: |
  1.1 1.2 1.3 2.1 2.2 2.3
  1.4 1.5 1.6 2.4 2.5 2.6
  3.1 3.2 3.3 3.4 3.5 3.6
doors: [[[1, 3], [2, 1]], [[1, 4], [3, 1]], [[2, 6], [3, 6]]]
goals: 2
hazards: [[3, 3], [1, 2]]
survivors: [[3, 5], [2, 2]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 4]}
  - {name: member_3, start: [3, 1]}
  - {name: member_4, start: [2, 4]}
fire_spread_per_step: 0.01
