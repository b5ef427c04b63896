# Zhao & Zelazo Fig. 4(a): two agents, g*_12 = -g*_21 = [1, 0], law (8). The bearing error
# goes to zero while the distance between the agents (the scale) and their midpoint (the
# centroid) stay fixed (Thm 9).
name: fig04a-two-agents
formation:
  dimension: 2
  bearings: [[1, 0]]
  edges: [[0, 1]]
control: {law: global, gain: 1.0}
initial:
  positions: [[0, 0], [0.5, 1.5]]
integration: {dt: 0.01, duration: 15.0}
