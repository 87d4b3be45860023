# Test building: three rooms of nine blocks, too large for the member MDP (3^9 block
# statuses, 102,036,672 states): the policies with member tables, the member node and the
# demo refuse it in one line before solving; the greedy baseline runs.
name: big-rooms
grid: |
  1.1 1.2 1.3 2.1 2.2 2.3 3.1 3.2 3.3
  1.4 1.5 1.6 2.4 2.5 2.6 3.4 3.5 3.6
  1.7 1.8 1.9 2.7 2.8 2.9 3.7 3.8 3.9
doors: [[[1, 3], [2, 1]], [[2, 3], [3, 1]]]
goals: 2
hazards: [[2, 5]]
survivors: [[1, 9], [3, 7]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [3, 3]}
