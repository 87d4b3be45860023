# One member robot, in its own namespace (its name) inside the team's namespace.
#   ros2 launch hrl_search_bringup member.launch.yaml robot:=member_2 \
#       camera_topic:=/member_2/front_camera/image_raw
launch:
- arg:
    name: robot
    default: member_1
    description: the robot's name in the building file; also its namespace
- arg:
    name: namespace
    default: ''
    description: the team's namespace, absolute (/team_a), or '' for the root
- arg:
    name: building_file
    default: ''
    description: building YAML shared by the whole team ('' = the embedded paper building)
- arg:
    name: params_file
    default: $(find-pkg-share member_node)/config/member.yaml
    description: the member's parameters
- arg:
    name: camera_topic
    default: camera/image_raw
    description: the camera the member classifies (remap to a real camera's topic)
- arg:
    name: seed
    default: '0'
    description: seed of exploration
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
    description: folder of the robot's Q-table <robot>.npz ('' = <cache_dir>/qtables/<building name>)
- arg:
    name: use_sim_time
    default: 'true'
    description: follow /clock (true with the sim)
- group:
  - push_ros_namespace:
      namespace: $(var namespace)
  - push_ros_namespace:
      namespace: $(var robot)
  - node:
      pkg: member_node
      exec: member
      name: member
      output: screen
      param:
      - from: $(var params_file)
      - name: building_file
        value: $(var building_file)
      - name: seed
        value: $(var seed)
      - name: use_sim_time
        value: $(var use_sim_time)
      - name: cache_dir
        value: $(var cache_dir)
      - name: qtable_dir
        value: $(var qtable_dir)
      - name: team_key_file
        value: $(var team_key_file)
      remap:
      - from: camera/image_raw
        to: $(var camera_topic)
      - from: /clock
        to: $(var namespace)/clock
