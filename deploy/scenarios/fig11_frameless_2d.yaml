# Zhao & Zelazo Fig. 11: no global frame, R^2, n = 4, m = 5: the shape of Fig. 4(b) under the
# planar analogue of law (19) with SO(2) attitudes; random positions and orientations
# (within 80 degrees of a common frame, so Assumption 2 holds).
name: fig11-frameless-2d
formation:
  dimension: 2
  positions: [[0, 0], [0, 1], [1, 1], [1, 0]]
  edges: [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
control: {law: frameless, gain: 1.0}
initial:
  positions: {random: {seed: 11, spread: 2.0}}
  orientations: {random: {seed: 12, max_angle_deg: 80}}
integration: {dt: 0.01, duration: 30.0}
