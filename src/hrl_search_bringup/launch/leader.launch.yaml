# The leader alone, for a team whose sim (or real robots) and members run elsewhere.
#   ros2 launch hrl_search_bringup leader.launch.yaml namespace:=/team_a
launch:
- arg:
    name: namespace
    default: ''
    description: the team's namespace, absolute (/team_a), or '' for the root; the leader runs in it
- arg:
    name: building_file
    default: ''
    description: building YAML shared by the whole team ('' = the embedded paper building)
- arg:
    name: params_file
    default: $(find-pkg-share leader_node)/config/leader.yaml
    description: the leader's parameters
- arg:
    name: use_sim_time
    default: 'true'
    description: follow /clock (true with the sim)
- group:
  - push_ros_namespace:
      namespace: $(var namespace)
  - node:
      pkg: leader_node
      exec: leader
      name: leader
      output: screen
      param:
      - from: $(var params_file)
      - name: building_file
        value: $(var building_file)
      - name: use_sim_time
        value: $(var use_sim_time)
      remap:
      - from: /clock
        to: $(var namespace)/clock
