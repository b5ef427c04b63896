# Tron et al. Fig. 7 style: two near-cliques in 2-D sharing agent 2: K5 on agents 0-4 without
# [0, 2] (edges 0-8) and K5 on agents 2, 5, 6, 7, 8 without [5, 7] (edges 9-17). Agent 2 is a
# cut vertex, each side scales about it on its own: two rigid components, null(M) dimension 2.
dimension: 2
positions:
  - [0, 0]
  - [1, -0.2]
  - [1.4, 0.8]
  - [0.5, 1.3]
  - [-0.3, 0.7]
  - [2.3, 0.5]
  - [2.6, 1.6]
  - [1.9, 2.2]
  - [1.1, 1.9]
edges:
  - [0, 1]
  - [0, 3]
  - [0, 4]
  - [1, 2]
  - [1, 3]
  - [1, 4]
  - [2, 3]
  - [2, 4]
  - [3, 4]
  - [2, 5]
  - [2, 6]
  - [2, 7]
  - [2, 8]
  - [5, 6]
  - [5, 8]
  - [6, 7]
  - [6, 8]
  - [7, 8]
