name: gap-1m-r04
description: "gap-1m-turn with UAVs of radius 0.4 m (0.8 m of the 1 m gap): the pair must turn in line and pass with 0.1 m to spare each side"
border: [[0, 0], [20, 0], [20, 20], [0, 20]]
obstacles:
  - polygon: [[9.5, 0], [10.5, 0], [10.5, 9.5], [9.5, 9.5]]
  - polygon: [[9.5, 10.5], [10.5, 10.5], [10.5, 20], [9.5, 20]]
formation:
  ideal_distance: 2.6
  min_distance: 2.0
  max_distance: 3.2
  uav_radius: 0.4
  object_width: 0.2
start: {x: 4, y: 10, yaw_deg: 90}
goal: {x: 16, y: 10, yaw_deg: 90}
