# Test building: one robot, two partitions of two blocks, no fire and no goals (the count
# only: a uniform prior). The survivor is in the partition the robot does not start in: a
# leader must learn from searching partition 1 empty that it is in partition 2.
name: solo
grid: |
  1.1 1.2 2.1 2.2
doors: [[[1, 2], [2, 1]]]
hazards: []
survivors: [[2, 2]]
robots:
  - {name: member_1, start: [1, 1]}
fire_spread_per_step: 0.0
