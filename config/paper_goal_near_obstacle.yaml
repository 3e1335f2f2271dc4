# The paper's second result (Fig. 4, "goals non-reachable with obstacles nearby"): goal
# (6.5, 2) is 1.17 m from the surface of the obstacle at (7.38, 3.76), within d0 = 2 m.
# Traditional stops short at about (6.4, 1.8), where the repulsion balances the attraction;
# improved and hybrid reach the goal (the d^n(q, goal) factor switches the repulsion off there).
apf_planner:
  ros__parameters:
    start: [2.0, 8.0]
    goal: [6.5, 2.0]
    obstacles:
      x: [1.4, 5.6, 2.2, 7.38]
      y: [5.0, 6.4, 1.6, 3.76]
      radius: [0.8, 1.0, 0.9, 0.8]
    # The paper's point robot on an ideal plant: the one-period end-point check (a real base's
    # horizon and margin, the defaults of planner.yaml, change the local-minimum path).
    safety:
      command_hold_periods: 1.0
      margin: 0.0
