# Zhao & Zelazo Fig. 9: law (8) with a global frame in R^2, n = 8, m = 16. The target is a
# regular octagon with each agent joined to its first and second neighbours around it
# (rank R = 2n - 3 = 13: infinitesimally bearing rigid); the start is random.
name: fig09-global-2d
formation:
  dimension: 2
  positions:
    - [2.0, 0.0]
    - [1.4142135623730951, 1.4142135623730951]
    - [0.0, 2.0]
    - [-1.4142135623730951, 1.4142135623730951]
    - [-2.0, 0.0]
    - [-1.4142135623730951, -1.4142135623730951]
    - [0.0, -2.0]
    - [1.4142135623730951, -1.4142135623730951]
  edges: [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 7], [0, 7],
          [0, 2], [1, 3], [2, 4], [3, 5], [4, 6], [5, 7], [0, 6], [1, 7]]
control: {law: global, gain: 1.0}
initial:
  positions: {random: {seed: 9, spread: 3.0}}
integration: {dt: 0.01, duration: 100.0}
