# Tron et al. Fig. 7 style, 3-D: two K4 (edges 0-5 on agents 0-3, edges 6-11 on agents 4-7)
# joined by three parallel, equally long edges 12 = [0, 4], 13 = [2, 6],
# 14 = [3, 7], all along x with length 3. The second clique can slide along x; its scale stays
# tied to the first. Rigid components {0..5}, {6..11}, {12}, {13}, {14}; interdependent sets
# {0..11} and {12, 13, 14}. null(M) dimension 2, rank deficiency 1.
dimension: 3
positions:
  - [0, 0, 0]
  - [1, 0, 0.1]
  - [0.3, 1, 0]
  - [0.4, 0.3, 1]
  - [3, 0, 0]
  - [4, 0.2, 0.1]
  - [3.3, 1, 0]
  - [3.4, 0.3, 1]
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
  - [0, 4]
  - [2, 6]
  - [3, 7]
