# Tron et al. Fig. 5 / Cor 12: a single cycle of m = 4 > d + 1 edges in 2-D is flexible:
# null(M) has dimension m - d = 2, every edge is its own component.
dimension: 2
positions:
  - [0, 0]
  - [2, 0]
  - [2.2, 1.7]
  - [0.1, 1.4]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [3, 0]
