name: narrow-wall
description: "Chapter 7.2: wall with a 1.8 m passage, narrower than the UAV spacing"
border: [[0, 0], [30, 0], [30, 16], [0, 16]]
obstacles:
  - polygon: [[14.5, 0], [15.5, 0], [15.5, 7.1], [14.5, 7.1]]
  - polygon: [[14.5, 8.9], [15.5, 8.9], [15.5, 16], [14.5, 16]]
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 6, y: 8, yaw_deg: 90}
goal: {x: 24, y: 8, yaw_deg: 90}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
