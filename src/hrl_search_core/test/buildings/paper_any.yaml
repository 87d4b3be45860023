# Test building: the paper's Fig. 3 with uniform goal priors (the team is told two survivors,
# nowhere in particular); otherwise paper.yaml. Used by docs/results.md (--draw).
name: paper-fig3-any
grid: |
  1.1 1.2 2.1 2.2
  1.3 1.4 2.3 2.4
  1.5 1.6 2.5 2.6
  .   1.7 2.7 .
doors: [[[1, 7], [2, 7]]]
goals:
  - any
  - any
hazards: [[1, 3], [2, 5]]
survivors: [[2, 4], [1, 6]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 2]}
  - {name: member_3, start: [2, 1]}
fire_spread_per_step: 0.01
