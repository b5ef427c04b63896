# Zhao & Zelazo Fig. 12: no global frame, R^3, n = 8, m = 13: the cube with one body diagonal
# of Fig. 10 under law (19). Random positions and attitudes within 80 degrees of a common
# frame (Assumption 2). The built-in scenario of README's first command.
name: fig12-frameless-3d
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
control: {law: frameless, gain: 1.0}
initial:
  positions: {random: {seed: 12, spread: 2.0}}
  orientations: {random: {seed: 13, max_angle_deg: 80}}
integration: {dt: 0.01, duration: 30.0}
