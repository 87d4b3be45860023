# A move of one member robot, one block per command: the paper's five actions (eq. 5).
# Published by each member on <robot>/cmd_move; the sim executes it per the building's move
# rules (a move into a wall or off the grid leaves the robot where it is).

# Action, numbered as in the paper's results (member case D: action 2 = Right)
uint8 ACTION_LEFT=1
uint8 ACTION_RIGHT=2
uint8 ACTION_STRAIGHT=3     # one row up
uint8 ACTION_BACK=4         # one row down
uint8 ACTION_STAY=5

std_msgs/Header header      # stamp: sim time the move was decided
string robot_name           # robot to move, e.g. "member_1"; must match the namespace
uint8 action 5              # one of ACTION_* above; defaults to ACTION_STAY
uint32 sequence             # increases by one per command from this process
