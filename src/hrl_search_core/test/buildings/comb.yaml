# Test building: a corridor (partition 1, one row) over a row of rooms (partition 2),
# joined by a door at each end; four robots, all starting at the west end, three survivors
# to the east, goals given as a count (uniform), and the fire between: member_4 starts
# beside it, and the way east along the rooms runs through it (p = 4, r = 2, q = 3).
name: comb
grid: |
  1.1 1.2 1.3 1.4 1.5 1.6
  2.1 2.2 2.3 2.4 2.5 2.6
doors: [[[1, 1], [2, 1]], [[1, 6], [2, 6]]]
goals: 3
hazards: [[2, 3]]
survivors: [[2, 4], [1, 6], [2, 5]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 2]}
  - {name: member_3, start: [2, 1]}
  - {name: member_4, start: [2, 2]}
fire_spread_per_step: 0.01
