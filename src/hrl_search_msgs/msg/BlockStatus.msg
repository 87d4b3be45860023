# A member's classification of the block it is in, from its camera, and the block it
# claims (drives into next). Published by each member on <robot>/block_status once per
# classified frame it acts on.

# Block status, as in the paper (Bc, B): unknown, friendly or hazardous
uint8 STATUS_UNKNOWN=0
uint8 STATUS_FRIENDLY=1
uint8 STATUS_HAZARDOUS=2

std_msgs/Header header      # stamp: sim time of the camera frame that was classified
string robot_name           # reporting robot, e.g. "member_1"
uint16 partition            # partition of the block, 1-based
uint16 block                # block within the partition, 1-based
uint8 status 0              # one of STATUS_* above
float32 confidence          # classifier confidence in status [0, 1]
bool survivor_seen          # true if a survivor (goal) is seen in this block
uint16 claim_partition      # the block this robot drives into next (its claim; 0 0 = none),
uint16 claim_block          #   so that companions leave it to this robot
bool claim_underway         # true: that move was sent with this frame; false: it is the move
                            #   this robot means to take at its next step (after a look)
uint32 sequence             # increases by one per report from this process; restarts at 0
uint8[32] mac               # HMAC-SHA256 under the team key of every other field (hrl_search_ros.auth);
                            # all zero = unsigned (accepted only by nodes without a team_key_file)
