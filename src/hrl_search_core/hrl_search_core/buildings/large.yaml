# A larger building: three partitions of six blocks in a row, joined by two
# doors, four robots and three survivors (p = 4, r = 3, q = 3).
# The team knows grid, doors, robot starts and goals; survivors, hazards and
# fire_spread_per_step are for the sim only.
name: three-wings
grid: |
  1.1 1.2 2.1 2.2 3.1 3.2
  1.3 1.4 2.3 2.4 3.3 3.4
  1.5 1.6 2.5 2.6 3.5 3.6
doors: [[[1, 6], [2, 5]], [[2, 6], [3, 5]]]
goals:                           # one survivor per wing is expected
  - {partitions: [1]}
  - {partitions: [2]}
  - {partitions: [3]}
hazards: [[1, 3], [2, 2], [3, 4]]
survivors: [[1, 2], [2, 6], [3, 3]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 5]}
  - {name: member_3, start: [2, 1]}
  - {name: member_4, start: [3, 1]}
fire_spread_per_step: 0.01
