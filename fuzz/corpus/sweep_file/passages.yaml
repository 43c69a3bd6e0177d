name: passages
seed: 0
maps:
  - without-obstacles
  - {generator: random, seeds: [1]}
planners:
  - {algorithm: trrt-path}
  - {algorithm: rrt-path, guide: astar, step: [0.2, 0.3]}
seeds: 2
simulate:
  flights: 2
  mission: carry
  sync: true
  grippers: false
  start_offset: {uav2: {uniform: [0, 1.0]}}
  stall: {uav: {choice: [uav1, uav2]}, start: {uniform: [5, 20]}, duration: 1.0, probability: 0.3}
  wind: {mean_x: {normal: [0, 1.0]}, mean_y: 0, gust: {uniform: [0, 0.8]}}
batch_size: 4
