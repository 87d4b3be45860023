# Parameters of the leader node, with their defaults.
#   scripts/run_node.sh leader_node leader --ros-args --params-file src/leader_node/config/leader.yaml
/**:
  ros__parameters:
    use_sim_time: true        # follow the sim's /clock
    building_file: ""         # building YAML shared by sim, leader and members; "" = embedded paper building (read-only)
    heartbeat_timeout: 2.0    # a member not heard for this long is failed and put on standby [s, sim time] (writable at run time)
    heartbeat_period: 0.5     # members' heartbeat period; the leader checks for silent members 4 times as often [s, sim time] (writable at run time)
    team_state_period: 1.0    # period of /leader/team_state [s, sim time] (writable at run time)
    decision_period: 1.0      # period of the leader policy's decisions [s, sim time] (writable at run time)
    policy_dwell: 10.0        # a robot keeps a policy order at least this long [s, sim time]
    policy: q_learning        # q_learning (eq. 8 trained on the leader MDP), mdp (value iteration), greedy (frontier leader, no model: teams of any size) or none (rules only) (read-only)
    cache_dir: ""             # folder of cached policies; "" = $XDG_CACHE_HOME/hrl_search (read-only)
    block_size: 5.0           # side of one block in the map frame of ~/markers, as the sim's block_size [m] (read-only)
    team_key_file: ""         # team key (mode 600) signing heartbeats, block reports and orders; "" = no authentication (read-only)
