step: 0.25
goal_bias: 0.1
max_nodes: 5000
