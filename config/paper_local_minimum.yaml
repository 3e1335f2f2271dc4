# The paper's third result (Fig. 5): a local minimum.  Three disks form a cup across the
# straight line from the start (2, 8) to the goal (6.5, 2); the obstacle near the goal of
# Fig. 4 stays.  Traditional and improved are trapped in front of the cup; the hybrid escapes
# along the navigation function and reaches the goal.
apf_planner:
  ros__parameters:
    start: [2.0, 8.0]
    goal: [6.5, 2.0]
    obstacles:
      x: [4.28, 5.30, 2.66, 7.38]
      y: [4.96, 6.35, 4.37, 3.76]
      radius: [0.8, 0.8, 0.8, 0.8]
    # The paper's point robot on an ideal plant: the one-period end-point check (a real base's
    # horizon and margin, the defaults of planner.yaml, change the local-minimum path).
    safety:
      command_hold_periods: 1.0
      margin: 0.0
