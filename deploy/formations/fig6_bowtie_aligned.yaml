# Tron et al. Fig. 6: the graph of fig6_bowtie.yaml, but agents 0, 1 and 3 are collinear. The
# new edge [0, 3] is then parallel to edges 0 and 3, its M_cycle has identical columns (rank 1)
# and the framework stays flexible; another edge, e.g. [2, 3], makes it rigid.
dimension: 2
positions:
  - [0, 0]
  - [1, 0.2]
  - [0.6, 1]
  - [2, 0.4]
  - [1.6, 1.4]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 0]
  - [1, 3]
  - [3, 4]
  - [4, 1]
