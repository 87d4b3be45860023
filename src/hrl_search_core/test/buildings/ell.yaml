# Test building: an L of three partitions (two stacked rooms, then a corridor foot to the
# right), three robots, two survivors and no goals: the team is told the count only
# (uniform priors). Nobody starts in the foot (partition 3), and member_2 starts beside a
# burning block on the way there (p = 3, r = 3, q = 2).
name: ell
grid: |
  1.1 1.2 .   .   .   .
  1.3 1.4 .   .   .   .
  2.1 2.2 .   .   .   .
  2.3 2.4 3.1 3.2 3.3 3.4
doors: [[[1, 3], [2, 1]], [[2, 4], [3, 1]]]
hazards: [[2, 2]]
survivors: [[3, 4], [1, 4]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [2, 1]}
  - {name: member_3, start: [1, 2]}
fire_spread_per_step: 0.02
