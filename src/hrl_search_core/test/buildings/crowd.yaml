# Test building: four_rooms.yaml with six robots (p = 6, r = 4, q = 4): too large for
# the leader MDP even with robots alike (70,326,144 lumped states).
name: crowd
grid: |
  1.1 1.2 2.1 2.2
  1.3 1.4 2.3 2.4
  3.1 3.2 4.1 4.2
  3.3 3.4 4.3 4.4
doors: [[[1, 2], [2, 1]], [[1, 3], [3, 1]], [[2, 4], [4, 2]], [[3, 4], [4, 3]]]
goals: 4
hazards: [[1, 4], [4, 1]]
survivors: [[1, 1], [2, 4], [3, 2], [4, 4]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [2, 2]}
  - {name: member_3, start: [3, 3]}
  - {name: member_4, start: [4, 4]}
  - {name: member_5, start: [1, 2]}
  - {name: member_6, start: [3, 4]}
