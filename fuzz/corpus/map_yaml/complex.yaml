name: complex
description: "Chapter 7.3.1: several narrow passages, a concave block and poles"
border: [[0, 0], [46, 0], [46, 24], [0, 24]]
obstacles:
  - polygon: [[10, 0], [11, 0], [11, 18], [10, 18]]
  - polygon: [[10, 20], [11, 20], [11, 24], [10, 24]]
  - polygon: [[22, 0], [23, 0], [23, 3], [22, 3]]
  - polygon: [[22, 5], [23, 5], [23, 12], [22, 12]]
  - polygon: [[22, 14], [23, 14], [23, 24], [22, 24]]
  - polygon: [[34, 0], [35, 0], [35, 8], [34, 8]]
  - polygon: [[34, 10], [35, 10], [35, 24], [34, 24]]
  - polygon: [[14, 6], [19, 6], [19, 8], [16, 8], [16, 13], [14, 13]]
  - circle: {center: [5, 6], radius: 0.2}
  - circle: {center: [6, 16], radius: 0.2}
  - circle: {center: [28, 18], radius: 0.2}
  - circle: {center: [29, 6], radius: 0.2}
  - circle: {center: [40, 16], radius: 0.2}
  - circle: {center: [41, 5], radius: 0.2}
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 4, y: 11, yaw_deg: 90}
goal: {x: 42, y: 11, yaw_deg: 90}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
