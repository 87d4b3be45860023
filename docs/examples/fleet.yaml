# The paper's building with robots named robot_a, robot_b, robot_c: the worked example of
# docs/ros_stack.md (the team in /fleet, each robot in /fleet/<name>).
#
# The paper's building (Fig. 3 and Fig. 5): two partitions of seven blocks side
# by side; the partitions' blocks 7 touch through a door.
#
# What the team (leader and members) may know: grid, doors, robot starts, goals.
# What only the sim knows: survivors, hazards, fire_spread_per_step.
name: fleet-example
grid: |
  1.1 1.2 2.1 2.2
  1.3 1.4 2.3 2.4
  1.5 1.6 2.5 2.6
  .   1.7 2.7 .
doors: [[[1, 7], [2, 7]]]        # pairs of [partition, block]
goals:                           # the team's priors: one entry per survivor to find (q = 2)
  - {partitions: [2]}            # goal 1: likely somewhere in partition 2 (uniform over it)
  - {partitions: [1]}            # goal 2: likely in partition 1; also: any, {blocks: [[p, b]]}
hazards: [[1, 3], [2, 5]]        # sim only: blocks on fire at the start
survivors: [[2, 4], [1, 6]]      # sim only: where the survivors are
robots:                          # p = 3 here; names are also ROS namespaces; never start in fire
  - {name: robot_a, start: [1, 1]}
  - {name: robot_b, start: [1, 2]}
  - {name: robot_c, start: [2, 1]}
fire_spread_per_step: 0.01       # sim only: chance a burning block ignites a neighbour, per step
