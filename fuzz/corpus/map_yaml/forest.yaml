name: forest
description: "Chapter 7.2: flight in a forest with an orientation change"
border: [[0, 0], [34, 0], [34, 20], [0, 20]]
obstacles:
  - circle: {center: [9, 4], radius: 0.25}
  - circle: {center: [10, 13], radius: 0.25}
  - circle: {center: [13, 8.5], radius: 0.25}
  - circle: {center: [15, 16], radius: 0.25}
  - circle: {center: [17, 3.5], radius: 0.25}
  - circle: {center: [18.5, 11], radius: 0.25}
  - circle: {center: [22, 6.5], radius: 0.25}
  - circle: {center: [23, 15], radius: 0.25}
  - circle: {center: [26, 10], radius: 0.25}
  - circle: {center: [12, 1.5], radius: 0.25}
  - circle: {center: [20, 18.5], radius: 0.25}
  - circle: {center: [7.5, 17.5], radius: 0.25}
  - circle: {center: [28, 4], radius: 0.25}
formation:
  ideal_distance: 3
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 3.5, y: 10, yaw_deg: 90}
goal: {x: 31, y: 14, yaw_deg: 0}
flight:
  altitude: 2.5
  max_speed: 1.0
  max_acceleration: 1.0
  dt: 0.2
