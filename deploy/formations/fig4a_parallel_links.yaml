# Tron et al. Fig. 4(a): two rigid blocks (K4 on agents 0-3, edges 0-5; K4 on agents 4-7,
# edges 6-11) joined by three exactly parallel, equally long edges 12, 13, 14.
# Block B can slide along the links: the scale of B is still tied to A (the three links sit at
# three different heights), so edges 0-11 are one interdependent set, but they are not
# connected: rigid components {0..5} and {6..11}. The links all have scale 3 s + t, one
# interdependent set {12, 13, 14} of three single-edge components. null(M) dimension 2,
# rank deficiency 1.
dimension: 2
positions:
  - [0, 0]
  - [0.3, 1]
  - [0, 2]
  - [-1, 1]
  - [3, 0]
  - [3.3, 1]
  - [3, 2]
  - [4, 1]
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
  - [1, 5]
  - [2, 6]
