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
