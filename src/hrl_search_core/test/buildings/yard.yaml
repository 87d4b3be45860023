# Test building, written and committed before any mission ran on it (a holdout, 2026-12-15):
# a U of three partitions round an open yard: the west wing (partition 1) and the east
# wing (partition 3) join only through the south range (partition 2), one door each; four
# robots, two of them in the west wing; two survivors, goals given as a count (uniform).
name: yard
grid: |
  1.1 1.2 .   .   3.1 3.2
  1.3 1.4 .   .   3.3 3.4
  1.5 1.6 2.1 2.2 3.5 3.6
  .   2.3 2.4 2.5 2.6 .
doors: [[[1, 6], [2, 3]], [[2, 2], [3, 5]]]
goals: 2
hazards: [[2, 5], [1, 3]]
survivors: [[3, 4], [1, 2]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 5]}
  - {name: member_3, start: [2, 4]}
  - {name: member_4, start: [3, 2]}
fire_spread_per_step: 0.01
