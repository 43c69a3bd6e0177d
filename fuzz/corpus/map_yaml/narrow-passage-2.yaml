name: narrow-passage-2
description: "Table 6.1 (c): two walls with offset 2 m gaps"
border: [[0, 0], [40, 0], [40, 20], [0, 20]]
obstacles:
  - polygon: [[13, 0], [14, 0], [14, 3], [13, 3]]
  - polygon: [[13, 5], [14, 5], [14, 20], [13, 20]]
  - polygon: [[26, 0], [27, 0], [27, 15], [26, 15]]
  - polygon: [[26, 17], [27, 17], [27, 20], [26, 20]]
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 5, y: 10, yaw_deg: 90}
goal: {x: 35, y: 10, yaw_deg: 90}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
