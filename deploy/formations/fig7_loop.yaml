# Tron et al. Fig. 7 style: a loop of 8 agents in 2-D. Flexible by Cor 12: null(M) has
# dimension 8 - 2 = 6 and, the bearings being generic, every edge is its own rigid component.
# Rank deficiency 5: five new edges are needed in 2-D.
dimension: 2
positions:
  - [2, 0]
  - [1.556, 1.556]
  - [0, 2.4]
  - [-1.414, 1.414]
  - [-2.2, 0]
  - [-1.697, -1.697]
  - [0, -2]
  - [1.556, -1.556]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [4, 5]
  - [5, 6]
  - [6, 7]
  - [7, 0]
