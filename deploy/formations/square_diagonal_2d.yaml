# A square with one diagonal in 2-D: two triangles sharing an edge, infinitesimally rigid
# (rank 2n - 3 = 5), one rigid component.
dimension: 2
positions:
  - [0, 0]
  - [1, 0]
  - [1, 1]
  - [0, 1]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [3, 0]
  - [0, 2]
