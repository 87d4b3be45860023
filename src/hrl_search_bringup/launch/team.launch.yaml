# The whole team: the sim, the leader and one member per robot. scripts/demo.sh reads this
# file to start its team (hrl_search_tools.launch_file), so the demo runs what ros2 launch
# runs. Up to eight robots: robot_1..robot_8 name them (none = no such robot; the paper
# building has three, large.yaml four); sim:=false runs the team on real robots. A team
# too large for the leader MDP takes leader_policy:=greedy, the frontier leader.
#   ros2 launch hrl_search_bringup team.launch.yaml namespace:=/team_a seed:=1
launch:
- arg:
    name: namespace
    default: ''
    description: the team's namespace, absolute (/team_a), or '' for the root; two teams on one domain need two
- arg:
    name: building_file
    default: ''
    description: building YAML shared by the whole team ('' = the embedded paper building)
- arg:
    name: robot_1
    default: member_1
    description: first robot's name in the building file
- arg:
    name: robot_2
    default: member_2
    description: second robot's name in the building file
- arg:
    name: robot_3
    default: member_3
    description: third robot's name in the building file
- arg:
    name: robot_4
    default: none
    description: fourth robot's name in the building file (none = the building has three)
- arg:
    name: robot_5
    default: none
    description: fifth robot's name in the building file (none = no such robot)
- arg:
    name: robot_6
    default: none
    description: sixth robot's name in the building file (none = no such robot)
- arg:
    name: robot_7
    default: none
    description: seventh robot's name in the building file (none = no such robot)
- arg:
    name: robot_8
    default: none
    description: eighth robot's name in the building file (none = no such robot)
- arg:
    name: leader_policy
    default: q_learning
    description: the leader's policy, q_learning, mdp, greedy (the frontier leader, no model, for teams too large for the leader MDP) or none (rules only)
- arg:
    name: seed
    default: '0'
    description: seed of the world (sim) and of exploration (members)
- arg:
    name: real_time_factor
    default: '2.0'
    description: sim seconds per wall second
- arg:
    name: sim
    default: 'true'
    description: start the PyBullet sim (false on real robots)
- arg:
    name: sim_params_file
    default: $(find-pkg-share hrl_search_sim)/config/sim.yaml
    description: the sim's parameters
- arg:
    name: leader_params_file
    default: $(find-pkg-share leader_node)/config/leader.yaml
    description: the leader's parameters
- arg:
    name: member_params_file
    default: $(find-pkg-share member_node)/config/member.yaml
    description: every member's parameters
- arg:
    name: cache_dir
    default: ''
    description: folder of the cached MDP solutions ('' = $XDG_CACHE_HOME/hrl_search)
- arg:
    name: team_key_file
    default: ''
    description: team key (mode 600) signing heartbeats, reports and orders ('' = no authentication)
- arg:
    name: qtable_dir
    default: ''
    description: folder of the members' Q-tables ('' = <cache_dir>/qtables/<building name>)
- let:
    name: launch_dir
    value: $(find-pkg-share hrl_search_bringup)/launch
- group:
  - push_ros_namespace:
      namespace: $(var namespace)
  - node:
      if: $(var sim)
      pkg: hrl_search_sim
      exec: sim
      name: sim
      output: screen
      param:
      - from: $(var sim_params_file)
      - name: building_file
        value: $(var building_file)
      - name: seed
        value: $(var seed)
      - name: real_time_factor
        value: $(var real_time_factor)
      remap:
      - from: /clock
        to: $(var namespace)/clock
- include:
    file: $(var launch_dir)/leader.launch.yaml
    arg:
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var leader_params_file)
    - name: policy
      value: $(var leader_policy)
    - name: cache_dir
      value: $(var cache_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_1) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_1)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_2) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_2)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_3) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_3)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_4) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_4)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_5) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_5)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_6) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_6)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_7) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_7)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
- include:
    if: $(not-equals $(var robot_8) none)
    file: $(var launch_dir)/member.launch.yaml
    arg:
    - name: robot
      value: $(var robot_8)
    - name: namespace
      value: $(var namespace)
    - name: building_file
      value: $(var building_file)
    - name: params_file
      value: $(var member_params_file)
    - name: cache_dir
      value: $(var cache_dir)
    - name: qtable_dir
      value: $(var qtable_dir)
    - name: team_key_file
      value: $(var team_key_file)
    - name: seed
      value: $(var seed)
    - name: use_sim_time
      value: $(var sim)
