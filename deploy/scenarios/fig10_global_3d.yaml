# Zhao & Zelazo Fig. 10: law (8) with a global frame in R^3, n = 8, m = 13: a cube with one
# body diagonal (rank R = 3n - 4 = 20), from a random start.
name: fig10-global-3d
formation:
  dimension: 3
  positions:
    - [0, 0, 0]
    - [0, 0, 1]
    - [0, 1, 0]
    - [0, 1, 1]
    - [1, 0, 0]
    - [1, 0, 1]
    - [1, 1, 0]
    - [1, 1, 1]
  # 12 cube edges plus the body diagonal 0-7 (a cube alone has rank 18 < 3n - 4 = 20)
  edges: [[0, 1], [0, 2], [0, 4], [1, 3], [1, 5], [2, 3], [2, 6], [3, 7], [4, 5], [4, 6],
          [5, 7], [6, 7], [0, 7]]
control: {law: global, gain: 1.0}
initial:
  positions: {random: {seed: 10, spread: 2.0}}
integration: {dt: 0.01, duration: 80.0}
