name: narrow-passage-1
description: "Table 6.1 (b): a wall with one 2 m gap"
border: [[0, 0], [40, 0], [40, 20], [0, 20]]
obstacles:
  - polygon: [[19, 0], [21, 0], [21, 9], [19, 9]]
  - polygon: [[19, 11], [21, 11], [21, 20], [19, 20]]
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 6, y: 10, yaw_deg: 90}
goal: {x: 34, y: 10, yaw_deg: 90}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
