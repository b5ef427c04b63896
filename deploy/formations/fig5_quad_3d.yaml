# Tron et al. Fig. 5: a single non-planar cycle of m = d + 1 = 4 edges in 3-D is rigid.
dimension: 3
positions:
  - [0, 0, 0]
  - [2, 0, 0]
  - [2, 1.5, 0.3]
  - [0.2, 1.2, 1.1]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [3, 0]
