# Tron et al. Fig. 5 / Cor 12: a single cycle of m = 5 > d + 1 edges in 3-D is flexible:
# null(M) has dimension m - d = 2, every edge is its own component.
dimension: 3
positions:
  - [0, 0, 0]
  - [2, 0, 0.2]
  - [2.5, 1.5, 0.4]
  - [1, 2.4, 1]
  - [-0.6, 1.2, 0.5]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [4, 0]
