# Test building: a T of three partitions (a corridor wing on top, two wings below),
# four robots, two survivors (p = 4, r = 3, q = 2).
name: tee
grid: |
  1.1 1.2 1.3 1.4 1.5 1.6
  .   2.1 2.2 3.1 3.2 .
  .   2.3 2.4 3.3 3.4 .
  .   2.5 2.6 3.5 3.6 .
doors: [[[1, 2], [2, 1]], [[1, 5], [3, 2]]]
goals:
  - {partitions: [2, 3]}         # goal 1: somewhere in a lower wing
  - {blocks: [[1, 1], [1, 6]]}   # goal 2: at one end of the corridor
hazards: [[2, 6], [1, 3]]
survivors: [[3, 4], [1, 6]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 4]}
  - {name: member_3, start: [2, 1]}
  - {name: member_4, start: [3, 1]}
