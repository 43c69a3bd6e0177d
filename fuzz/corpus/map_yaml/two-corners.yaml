name: two-corners
description: "Table 6.1 (d): corridor with a 90 degree and a 60 degree corner"
border: [[0, 6.5], [21.5, 6.5], [21.5, 22], [26.165, 23.25], [34.165, 9.394], [29.835, 6.894], [26.5, 12.67], [26.5, 1.5], [0, 1.5]]
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 4, y: 4, yaw_deg: 0}
goal: {x: 30, y: 11.6077, yaw_deg: -60}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
