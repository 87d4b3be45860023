# Test building, written and committed before any mission ran on it (a holdout, 2026-12-15):
# partitions of different sizes, a ward of six rooms (partition 1), a wing of four
# (partition 2) behind a door from the ward, and a corridor of three (partition 3) below
# the ward with a door at each end; four robots, two survivors, goals as a count.
name: wards
grid: |
  1.1 1.2 1.3 2.1 2.2
  1.4 1.5 1.6 2.3 2.4
  3.1 3.2 3.3 .   .
doors: [[[1, 3], [2, 1]], [[1, 4], [3, 1]], [[1, 6], [3, 3]]]
goals: 2
hazards: [[1, 6], [2, 1]]
survivors: [[2, 3], [3, 1]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [2, 4]}
  - {name: member_3, start: [3, 2]}
  - {name: member_4, start: [1, 5]}
fire_spread_per_step: 0.01
