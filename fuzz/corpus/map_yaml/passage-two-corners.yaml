name: passage-two-corners
description: "Chapter 7.3.2: 4 m passage with a 90 degree and a sharp 50 degree corner"
border: [[0, 6], [18, 6], [18, 22], [21.532, 23.286], [30.531, 12.561], [27.467, 9.99], [22, 16.505], [22, 2], [0, 2]]
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 4, y: 4, yaw_deg: 0}
goal: {x: 26.4279, y: 14.3396, yaw_deg: -50}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
