"""
Headless missions: the team's own decision code on the pure world model, no ROS, no rendering.

- :mod:`.sensor_model`: a camera classification drawn from the OpenCV classifier's
  measured confusion (``hrl_search_core/data/sensor_confusion.json``);
- :mod:`.team_policies`: the team policies compared by the mission benchmark;
- :mod:`.runner`: one mission, a pure function of (building, seed, policy) -> result;
- :mod:`.env`: the same mission as a learner's environment (reset with a seed, step with
  the leader's orders, observation of what the leader knows, reward, done).
"""
