# Zhao & Zelazo Fig. 4(b): four agents, a square with one diagonal given by its bearings
# g*_12 = [0,1], g*_23 = [1,0], g*_34 = [0,-1], g*_41 = [-1,0], g*_13 = [sqrt2/2, sqrt2/2]
# (agents numbered from 0 here), law (8), from a collinear start: collinear initial formations
# are no obstacle to bearing-only control.
name: fig04b-square
formation:
  dimension: 2
  bearings:
    - [0, 1]
    - [1, 0]
    - [0, -1]
    - [-1, 0]
    - [0.70710678118654752, 0.70710678118654752]
  edges: [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
control: {law: global, gain: 1.0}
initial:
  positions: [[0, 0], [1, 0], [2, 0], [3, 0]]
integration: {dt: 0.01, duration: 20.0}
