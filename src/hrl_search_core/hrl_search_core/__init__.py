"""
The hrl_search decision layer, pure numpy: no rclpy, no pybullet.

Modules (``docs/architecture.md`` has a paragraph on each): ``vocabulary`` (the shared
terms), ``building`` (building files and move rules), ``mdp`` (the model contract),
``leader`` and ``member`` (the paper's models, each a package: model, kernel, sampler),
``solvers`` (value and policy iteration), ``learners`` (Q-learning, eq. 7 and eq. 8),
``team``, ``leader_policy``, ``member_agent``, ``member_health``, ``inbox``, ``policy_cache``,
``qtable_io`` (Q-table files).
"""
