# A TurtleBot-style differential-drive base that reports its pose on odom (README: "Driving a
# real robot"). Plan in the odometry frame: there is no tf2 in this package.
#   ros2 run apf_planner planner_node --ros-args --params-file config/turtlebot_differential.yaml
#   plan_path --params-file config/turtlebot_differential.yaml -p "goal:=[1.5, 0.0]"
apf_planner:
  ros__parameters:
    robot:
      kinematics: differential
      source: odometry
    frame_id: odom
    max_speed: 0.22
    max_angular_speed: 2.0
    max_linear_acceleration: 2.5
    max_angular_acceleration: 3.2
    rotate_in_place_angle: 0.785
    odom_timeout: 0.5
    robot_radius: 0.105
    goal_tolerance: 0.05
    workspace:
      center: [0.0, 0.0]
      radius: 3.0
    # The node ignores start on odometry (the robot is where odom says it is); plan_path
    # simulates the robot and starts it here, inside the 3 m workspace (the default start
    # (2, 8) lies outside it).
    start: [0.0, 0.0]
    obstacles:
      x: []
      y: []
      radius: []
