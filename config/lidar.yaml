# Obstacles from the robot's own lidar only (README: "Obstacles from a lidar").
#   ros2 run apf_planner planner_node --ros-args --params-file config/lidar.yaml \
#     -p "goal:=[3.5, 3.0]"
# The scan frame is base_scan (TurtleBot3), mounted at scan.offset in the base frame (no tf2).
apf_planner:
  ros__parameters:
    obstacle_sources: [scan]
    obstacle_timeout: 0.5          # s: a 10 Hz lidar that misses 5 scans stops the robot
    robot_radius: 0.2
    workspace:
      center: [0.0, 0.0]
      radius: 6.0
    start: [-3.5, -3.5]
    obstacles:                     # no obstacles.* circles: the lidar sees everything
      x: []
      y: []
      radius: []
    scan:
      frame_id: base_scan
      offset: [0.0, 0.0, 0.0]
      cluster_tolerance: 0.3
