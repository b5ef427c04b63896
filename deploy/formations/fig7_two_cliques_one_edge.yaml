# Tron et al. Fig. 7 style: two K4 in 2-D (edges 0-5 on agents 0-3, edges 6-11 on agents
# 4-7) joined by the single edge 12 = [1, 4]: three rigid components, null(M) dimension 3,
# rank deficiency 2.
dimension: 2
positions:
  - [0, 0]
  - [1, 0.1]
  - [0.4, 0.9]
  - [1.2, 1.1]
  - [3, 0.2]
  - [4, 0]
  - [3.5, 1.2]
  - [4.2, 0.9]
edges:
  - [0, 1]
  - [0, 2]
  - [0, 3]
  - [1, 2]
  - [1, 3]
  - [2, 3]
  - [4, 5]
  - [4, 6]
  - [4, 7]
  - [5, 6]
  - [5, 7]
  - [6, 7]
  - [1, 4]
