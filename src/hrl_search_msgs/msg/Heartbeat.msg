# Liveness report from one member robot to the leader.
# Published by each member on <robot>/heartbeat every heartbeat_period (default 0.5 s, sim time),
# also while on standby. The leader marks a robot failed when these stop for its timeout.

# Member health
uint8 HEALTH_UNKNOWN=0
uint8 HEALTH_OK=1
uint8 HEALTH_LOW_FUEL=2     # energy at or below the member's low_fuel_threshold
uint8 HEALTH_FAULT=3        # physical or logical fault (the paper's f = 1), see fault field

# Fault kind, when health is HEALTH_FAULT
uint8 FAULT_NONE=0
uint8 FAULT_SENSOR=1        # camera frames unusable
uint8 FAULT_ACTUATOR=2      # moves are not executed
uint8 FAULT_OTHER=3

# Mode the robot is in, as ordered by the leader
uint8 MODE_ACTIVE=0
uint8 MODE_STANDBY=1

std_msgs/Header header      # stamp: sim time the report was made; frame_id unused
string robot_name           # name from the building file, e.g. "member_1"
uint32 sequence             # increases by one per heartbeat from this process; restarts at 0
uint8 health 0              # one of HEALTH_* above; defaults to HEALTH_UNKNOWN
float32 energy              # remaining charge as a fraction [0, 1]; NaN if unknown
uint8 fault 0               # one of FAULT_* above; FAULT_NONE unless health is HEALTH_FAULT
uint16 partition            # partition the robot is in, 1-based; 0 = unknown
uint16 block                # block the robot is in within that partition, 1-based; 0 = unknown
uint16 assigned_partition   # partition the leader assigned, 1-based; 0 = no assignment yet
uint8 mode 0                # one of MODE_* above
uint8[32] mac               # HMAC-SHA256 under the team key of every other field (hrl_search_ros.auth);
                            # all zero = unsigned (accepted only by nodes without a team_key_file)
