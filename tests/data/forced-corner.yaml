name: forced-corner
description: "tests: a 1.7 m corridor turning by 140 degrees between two 8 m rooms (issue #21), which forces the pair to close up"
border: [[0.0000, 0.0000], [8.0000, 0.0000], [8.0000, 3.1500], [22.3354, 3.1500], [13.6520, 10.4362], [15.6768, 12.8493], [9.5484, 17.9916], [4.4061, 11.8632], [10.5344, 6.7209], [12.5592, 9.1340], [17.6646, 4.8500], [8.0000, 4.8500], [8.0000, 8.0000], [0.0000, 8.0000]]
formation: {ideal_distance: 3.0, min_distance: 2.0, max_distance: 3.4, uav_radius: 0.35, object_width: 0.2}
start: {x: 4, y: 4, yaw_deg: 0}
goal: {x: 10.0414, y: 12.3562, yaw_deg: 140}
