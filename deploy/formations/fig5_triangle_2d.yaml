# Tron et al. Fig. 5: a single cycle of m = d + 1 = 3 edges in 2-D is rigid.
dimension: 2
positions:
  - [0, 0]
  - [2, 0]
  - [0.7, 1.5]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 0]
