# Test building: a ring corridor of four partitions around a closed core, each joined to
# the next by a door, three robots with names of their own for four partitions, goal
# priors on blocks and on a partition (p = 3, r = 4, q = 2).
name: ring
grid: |
  1.1 1.2 1.3 2.1 2.2 2.3
  1.4 .   .   .   .   2.4
  4.1 .   .   .   .   3.1
  4.2 4.3 4.4 3.2 3.3 3.4
doors: [[[1, 3], [2, 1]], [[2, 4], [3, 1]], [[3, 2], [4, 4]], [[4, 1], [1, 4]]]
goals:
  - {blocks: [[3, 3], [3, 4]]}   # goal 1: in the far corner of the ring
  - {partitions: [4]}            # goal 2: somewhere in partition 4
hazards: [[2, 2], [4, 3]]
survivors: [[3, 4], [4, 2]]
robots:
  - {name: scout_a, start: [1, 1]}
  - {name: scout_b, start: [2, 3]}
  - {name: scout_c, start: [4, 4]}
fire_spread_per_step: 0.03
