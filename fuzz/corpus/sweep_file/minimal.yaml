maps: [narrow-passage-1]
planners: [{algorithm: rrt}]
seeds: [1, 2]
