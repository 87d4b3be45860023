# The leader's order to one member robot: search a partition, or stand by.
# Published by the leader on /<robot>/assignment (one topic per robot; reliable, transient
# local, depth 1, so a late or restarted member gets its current order) whenever it changes.

# Mode ordered
uint8 MODE_ACTIVE=0
uint8 MODE_STANDBY=1

# Reason for the order
uint8 REASON_UNKNOWN=0
uint8 REASON_INITIAL=1          # first assignment at start
uint8 REASON_POLICY=2           # chosen by the leader policy
uint8 REASON_HEARTBEAT_LOST=3   # heartbeats stopped for the timeout
uint8 REASON_FAULT=4            # the member reported a fault
uint8 REASON_LOW_FUEL=5         # the member reported low or empty fuel
uint8 REASON_RECOVERED=6        # a failed robot is heard again
uint8 REASON_REASSIGNED=7       # given the partition of a failed robot

std_msgs/Header header      # stamp: sim time of the order
string robot_name           # robot the order is for, e.g. "member_2"
uint16 partition            # partition to search, 1-based; 0 = none (standby)
uint8 mode 0                # one of MODE_* above
uint8 reason 0              # one of REASON_* above
string detail               # human-readable reason, e.g. "no heartbeat for 2.1 s"
uint32 sequence             # increases by one per order from this leader process; restarts at 0
uint8[32] mac               # HMAC-SHA256 under the team key of every other field (hrl_search_ros.auth);
                            # all zero = unsigned (accepted only by nodes without a team_key_file)
