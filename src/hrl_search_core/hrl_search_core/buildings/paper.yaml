# The paper's building (Fig. 3 and Fig. 5): two partitions of seven blocks side
# by side; the partitions' blocks 7 touch through a door.
name: paper-fig3
grid: |
  1.1 1.2 2.1 2.2
  1.3 1.4 2.3 2.4
  1.5 1.6 2.5 2.6
  .   1.7 2.7 .
doors: [[[1, 7], [2, 7]]]        # pairs of [partition, block]
hazards: [[1, 3], [2, 5]]        # blocks on fire at the start (unknown to the robots)
survivors: [[2, 4], [1, 6]]      # goals: one per survivor (q = 2 here)
robots:                          # p = 3 here; names are also ROS namespaces
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 3]}
  - {name: member_3, start: [2, 1]}
fire_spread_per_step: 0.01       # chance that a burning block ignites a neighbour, per step
