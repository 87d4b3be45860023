# The simulated world's truth, for evaluation only: no agent may subscribe to it.
# Published by the sim on /sim/ground_truth (reliable, transient local, depth 1) after every
# world step and every executed move.

# Block status, as in BlockStatus.msg (a block is hazardous when it burns; smoke alone is not)
uint8 STATUS_FRIENDLY=1
uint8 STATUS_HAZARDOUS=2

std_msgs/Header header          # stamp: sim time of this truth
uint32 step                     # world steps since the start (fire spread, destruction draws)
uint16[] block_partition        # per block, partition, 1-based; blocks in (partition, block) order
uint16[] block_number           # per block, block within its partition, 1-based
uint8[] block_status            # per block, one of STATUS_* above
bool[] survivor_present         # per block, true if a survivor lies there
string[] robot_names            # per robot, in building-file order
uint16[] robot_partition        # per robot, partition it is in, 1-based
uint16[] robot_block            # per robot, block it is in within that partition, 1-based
bool[] robot_alive              # per robot, false once destroyed
float32[] robot_energy          # per robot, battery left as a fraction [0, 1]
uint32[] robot_moves            # per robot, move commands executed so far
