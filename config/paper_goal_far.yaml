# The paper's first result (Fig. 3): goal (5.5, 2) farther than d0 = 2 m from every obstacle.
# Traditional, improved and hybrid all reach it.
apf_planner:
  ros__parameters:
    start: [2.0, 8.0]
    goal: [5.5, 2.0]
    obstacles:
      x: [1.4, 5.6, 2.2]
      y: [5.0, 6.4, 1.6]
      radius: [0.8, 1.0, 0.9]
    # The paper's point robot on an ideal plant: the one-period end-point check (a real base's
    # horizon and margin, the defaults of planner.yaml, change the local-minimum path).
    safety:
      command_hold_periods: 1.0
      margin: 0.0
