name: door-0.5
description: "issue #13 point 10: a 0.5 m doorway, narrower than UAVs of radius 0.4 (the pair needs 0.8 m)"
border: [[0, 0], [20, 0], [20, 10], [0, 10]]
obstacles:
  - polygon: [[9.5, 0], [10.5, 0], [10.5, 4.75], [9.5, 4.75]]
  - polygon: [[9.5, 5.25], [10.5, 5.25], [10.5, 10], [9.5, 10]]
formation:
  ideal_distance: 2.0
  min_distance: 1.8
  max_distance: 2.4
  uav_radius: 0.4
  object_width: 0.2
start: {x: 4, y: 5, yaw_deg: 0}
goal: {x: 16, y: 5, yaw_deg: 0}
