"""
The hrl_search decision layer, pure numpy: no rclpy, no pybullet.

Modules: ``building`` (building files and move rules), ``mdp`` (the interface of the
models), ``leader_mdp`` and ``member_mdp`` (the paper's models), ``solvers`` (value and
policy iteration), ``learners`` (Q-learning, eq. 7 and eq. 8), ``qtable_io`` (Q-table files).
"""
