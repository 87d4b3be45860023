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
    name: policy
    default: q_learning
    description: the leader's policy (overrides the params file's), q_learning, mdp, greedy (the frontier leader, no model, for teams too large for the leader MDP) or none (rules only)
- arg:
    name: cache_dir
    default: ''
    description: folder of the cached MDP solutions ('' = $XDG_CACHE_HOME/hrl_search)
- arg:
    name: team_key_file
    default: ''
    description: team key (mode 600) signing heartbeats, reports and orders ('' = no authentication)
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
      - name: policy
        value: $(var policy)
      - name: use_sim_time
        value: $(var use_sim_time)
      - name: cache_dir
        value: $(var cache_dir)
      - name: team_key_file
        value: $(var team_key_file)
      remap:
      - from: /clock
        to: $(var namespace)/clock
