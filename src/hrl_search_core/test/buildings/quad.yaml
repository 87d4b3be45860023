# Test building, written and committed before any mission ran on it (a holdout, 2026-12-15):
# an H of four partitions: the west wing split in two (partition 1 above, partition 4
# below, a door between), a crossbar of four rooms (partition 2) with a door to each, and
# the east wing (partition 3) behind one door from the crossbar; partitions of 3, 4, 5
# and 2 blocks; four robots, one to a partition; two survivors, goals as a count.
name: quad
grid: |
  1.1 .   .   3.1
  1.2 .   .   3.2
  1.3 2.1 2.2 3.3
  4.1 2.3 2.4 3.4
  4.2 .   .   3.5
doors: [[[1, 3], [2, 1]], [[4, 1], [2, 3]], [[2, 2], [3, 3]], [[1, 3], [4, 1]]]
goals: 2
hazards: [[3, 2], [2, 3]]
survivors: [[3, 5], [1, 1]]
robots:
  - {name: member_1, start: [1, 2]}
  - {name: member_2, start: [4, 1]}
  - {name: member_3, start: [2, 2]}
  - {name: member_4, start: [3, 4]}
fire_spread_per_step: 0.01
