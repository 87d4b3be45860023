# Parameters of the member node, with their defaults. Start it in the robot's namespace:
#   scripts/run_node.sh member_node member --ros-args -r __ns:=/member_1 \
#       --params-file src/member_node/config/member.yaml
/**:
  ros__parameters:
    use_sim_time: true        # follow the sim's /clock
    building_file: ""         # building YAML shared by sim, leader and members; "" = embedded paper building (read-only)
    robot_name: ""            # the robot's name in the building file; "" = the last token of the namespace (read-only)
    heartbeat_period: 0.5     # heartbeat period [s, sim time] (read-only)
    learning_rule: eq8        # eq8 (the paper's update, bootstraps on the MDP's V(s')) or eq7 (Q-learning) (read-only)
    learning_rate: 0.1        # alpha of eq. (7)/(8) (read-only)
    discount: 0.9             # gamma (read-only)
    epsilon: 0.05             # exploration probability per move (writable at run time)
    low_fuel_threshold: 0.1   # charge at or below which the robot reports low fuel [0, 1] (writable at run time)
    camera_timeout: 15.0      # no camera frame for this long is a fault [s, sim time] (writable at run time)
    min_confidence: 0.5       # frames classified below this confidence are not acted on [0, 1] (writable at run time)
    stay_period: 0.3          # a Stay step lasts this long; news (an order) ends it sooner [s, sim time] (writable at run time)
    move_timeout: 30.0        # a move the pose has not reported done after this long is given up [s, sim time] (writable at run time)
    arrival_tolerance: 1.0    # the pose within this of a block's centre puts the robot in that block [m] (writable at run time)
    classifier: hrl_search_opencv  # camera classifier: a built-in name or a module:Name entry point with classify(rgb) (read-only)
    knowledge_ttl: 60.0       # a friendly block seen longer ago counts as unknown again: the robot revisits it [s, sim time] (writable at run time)
    cache_dir: ""             # folder of the cached member MDP solution; "" = $XDG_CACHE_HOME/hrl_search (read-only)
    qtable_dir: ""            # folder of <robot>.npz; "" = <cache_dir>/qtables/<building name> (read-only)
    qtable_save_period: 30.0  # save the Q-table this often, and on shutdown [s, sim time] (writable at run time)
    seed: 0                   # seed of exploration (read-only)
    team_key_file: ""         # team key (mode 600) signing heartbeats, block reports and orders; "" = no authentication (read-only)
