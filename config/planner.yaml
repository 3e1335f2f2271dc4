# apf_planner: the defaults (the paper's values) and the embedded default world, the paper's
# local-minimum world (config/paper_local_minimum.yaml without a goal).
#   ros2 run apf_planner planner_node --ros-args --params-file config/planner.yaml
#   plan_path --params-file config/planner.yaml -p "goal:=[6.5, 2.0]"
# Floats are written as floats: rclpy refuses 2 where a double is declared.
apf_planner:
  ros__parameters:
    method: hybrid                 # traditional | improved | hybrid
    robot:
      kinematics: holonomic        # holonomic | differential (linear.x + angular.z)
      source: simulated            # simulated | odometry (a real robot's odom topic)
    attractive_gain: 0.5           # epsilon
    goal_switch_distance: 15.0     # d*_goal (m)
    repulsive_gain: 1.0            # eta
    influence_distance: 2.0        # d0 (m)
    repulsive_exponent: 2.0        # n
    navigation_k: 3.0              # the paper's k; the floor of the automatic k
    navigation:
      k_per_obstacle: 4.0          # automatic starting k = max(navigation_k, 4 M); 0.0 = fixed k
      k_max: 100000.0              # k doubles on a navigation-function stall, up to this
      release_distance: 1.0        # m closer than the trap point before the APF takes over
      release_alignment: 0.99      # ... and cos(APF, escape direction) above this
      max_switches: 5
      function: auto               # sphere_world | grid | auto (grid with a map, walls or lidar only)
    grid:
      resolution: 0.05             # m: cells of a grid the planner builds (a map keeps its own)
      occupied_thresh: 0.65        # a cell at least this likely occupied is an obstacle
      unknown_is_free: true        # plan optimistically through unknown cells
      wall_cost_distance: 0.3      # m: the grid field's paths keep this far off walls ...
      wall_cost_gain: 2.0          # ... paying up to this much extra per metre at contact
      window_size: 12.0            # m: the lidar belief's window (scan, no map, grid; <= 10^6 cells)
    local_minimum:
      window_steps: 10
      min_displacement: 0.125      # m over the window: less is a trap
      patience_steps: 400
      detour_ratio: 0.8            # hybrid: less than 0.8 x window travel closer to the goal
      force_tolerance: 1.0e-09
    control_rate: 20.0             # Hz
    max_speed: 1.0                 # m/s along the plan
    step_length: 0.05              # m: the planner's moving step (independent of speed and rate)
    max_angular_speed: 2.0         # rad/s (differential)
    max_linear_acceleration: 2.5   # m/s^2 (differential; stops are immediate)
    max_angular_acceleration: 3.2  # rad/s^2 (differential)
    rotate_in_place_angle: 0.785   # rad: turn in place above this heading error
    goal_tolerance: 0.05           # m
    max_steps: 20000
    robot_radius: 0.0              # m
    safety:
      command_hold_periods: 2.0    # the check covers a command this many periods + odom age
      margin: 0.02                 # m kept along the command's swept motion
    frame_id: map
    workspace:
      center: [0.0, 0.0]
      radius: 10.0
    start: [2.0, 8.0]
    start_yaw: 0.0                 # rad
    goal: []                       # none: wait for goal_pose (rcl reads [] as unset)
    obstacles:
      x: [4.28, 5.30, 2.66, 7.38]
      y: [4.96, 6.35, 4.37, 3.76]
      radius: [0.8, 0.8, 0.8, 0.8]
    # The ROS shell
    autostart: true
    enable_stamped_cmd_vel: false
    base_frame_id: base_link
    odom_timeout: 0.5              # s (robot.source odometry)
    obstacle_timeout: 0.0          # s; 0.0 = off
    obstacle_sources: [markers]    # markers, scan and/or map
    map:
      max_cells: 4000000           # a larger OccupancyGrid is refused undecoded
    tracking:
      enabled: true                # markers tracked by (ns, id): moving ones avoided by velocity
      position_noise: 0.01         # m: std of a marker's centre (slowest motion seen: 0.6 m/s)
      scan: true                   # the scan's compact objects (people, robots) tracked too
    scan:
      frame_id: base_scan
      offset: [0.0, 0.0, 0.0]      # x, y, yaw of the scan frame in the base frame
      cluster_tolerance: 0.3       # m
      time_source: stamp           # or receive: a sensor clock that is not the ROS clock
    max_obstacles: 1000
    path_max_poses: 1000
    visualization_rate: 10.0
