# Test building (2026-12-23): three partitions in a row, one door between each, of 6, 6
# and 4 blocks; three robots, one in each; two survivors, goals given as a count (uniform
# over the blocks, so the small partition holds less of each goal's mass). Written as a
# holdout; its first missions showed the planned leader taking the only robot out of the
# small partition (docs/results.md, "Search by block"), which led to the search scale.
name: line
grid: |
  1.1 1.2 1.3 2.1 2.2 2.3 3.1 3.2
  1.4 1.5 1.6 2.4 2.5 2.6 3.3 3.4
doors: [[[1, 6], [2, 4]], [[2, 3], [3, 1]]]
goals: 2
hazards: [[2, 2]]
survivors: [[3, 4], [1, 1]]
robots:
  - {name: member_1, start: [1, 5]}
  - {name: member_2, start: [2, 6]}
  - {name: member_3, start: [3, 2]}
fire_spread_per_step: 0.01
