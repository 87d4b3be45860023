# Parameters of the sim node, with their defaults (read-only unless marked writable). The sim makes /clock;
# it does not use sim time itself.
#   scripts/run_node.sh hrl_search_sim sim --ros-args --params-file sim/config/sim.yaml
/**:
  ros__parameters:
    building_file: ""           # building YAML shared by sim, leader and members; "" = embedded paper building
    seed: 0                     # seed of the layout, fire spread, destruction and sensor noise
    camera_width: 160           # camera image width [px]
    camera_height: 120          # camera image height [px]
    camera_period: 0.5          # sim time between two frames of each camera [s] (writable at run time)
    destroy_probability: 0.02   # chance per world step that a robot in a burning block is destroyed [0, 1]
    energy_per_move: 0.01       # battery spent per move [fraction of full]
    energy_per_stay: 0.002      # battery spent per Stay [fraction of full]
    distractor_density: 0.4     # chance a friendly block holds each kind of distractor [0, 1]
    real_time_factor: 2.0       # sim seconds per wall second (writable at run time)
    tick_period: 0.02           # wall time between /clock ticks [s]
    world_step_period: 1.0      # sim time between world steps (fire spread, destruction) [s]
    battery_period: 1.0         # sim time between battery reports [s] (writable at run time)
    move_duration: 8.0          # sim time a robot takes to drive into the next block (no frames on the way) [s] (writable at run time)
    pose_period: 0.5            # sim time between two pose reports of each robot, one more at each arrival [s] (writable at run time)
    command_delay: 0.25         # a move command starts this long after its stamp (the frame it answers), or when it comes if later: a fixed reaction time, so a seed repeats [s] (writable at run time)
