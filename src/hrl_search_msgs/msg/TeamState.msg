# The leader's summary of the team and the search, its MDP state {A, B, C, G, Sb}.
# Published by the leader on /leader/team_state (reliable, transient local, depth 1) at
# team_state_rate_hz and whenever it changes.

# Partition status, as in the paper (b_j)
uint8 PARTITION_UNKNOWN=0
uint8 PARTITION_FRIENDLY=1
uint8 PARTITION_HAZARDOUS=2

std_msgs/Header header          # stamp: sim time of the summary
RobotState[] robots             # one per robot of the building file, in file order
uint8[] partition_status        # per partition, index 0 = partition 1; one of PARTITION_* above
bool[] goal_achieved            # per goal (survivor) in building-file order; true once found
uint32 last_action              # leader action last taken, 1-based as in the paper
                                # (mu_ij = (i-1)*r + j, mu_sb_i = p*r + i, NOOP = p*r + p + 1);
                                # 0 = none yet
