# The leader's view of one member robot; an element of TeamState.robots.

# Robot state as the leader sees it (the paper's a_i and sb_i)
uint8 STATE_UNKNOWN=0       # never heard from
uint8 STATE_WORKING=1       # a_i = 1, sb_i = 1: heartbeats arriving, searching
uint8 STATE_STANDBY=2       # a_i = 0 or sb_i = 0: failed, or ordered to stand by

string robot_name           # name from the building file, e.g. "member_1"
uint8 state 0               # one of STATE_* above
uint16 partition            # assigned partition (the paper's c_i), 1-based; 0 = none
uint16 block                # last reported block in that partition, 1-based; 0 = unknown
float32 energy              # last reported charge as a fraction [0, 1]; NaN if never heard
builtin_interfaces/Time last_heard  # sim time of the last heartbeat; zero if never heard
string reason               # why the robot is in this state, e.g. "no heartbeat for 2.0 s"
