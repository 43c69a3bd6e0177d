name: gap-1m
description: "OMPL TRRT peer (issue 4): 20 x 20 m, one 1 m thick wall across it with a 1 m gap at its middle; pair in line with the gap at start and goal"
border: [[0, 0], [20, 0], [20, 20], [0, 20]]
obstacles:
  - polygon: [[9.5, 0], [10.5, 0], [10.5, 9.5], [9.5, 9.5]]
  - polygon: [[9.5, 10.5], [10.5, 10.5], [10.5, 20], [9.5, 20]]
formation:
  ideal_distance: 2.6
  min_distance: 2.0
  max_distance: 3.2
  uav_radius: 0.3
  object_width: 0.2
start: {x: 4, y: 10, yaw_deg: 0}
goal: {x: 16, y: 10, yaw_deg: 0}
