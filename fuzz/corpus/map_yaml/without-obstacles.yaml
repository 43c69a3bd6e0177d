name: without-obstacles
description: "Table 6.1 (a): no obstacles, orientation change"
border: [[0, 0], [30, 0], [30, 20], [0, 20]]
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 5, y: 10, yaw_deg: 90}
goal: {x: 25, y: 10, yaw_deg: 0}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
