# Tron et al. Fig. 4(b): as fig4a_parallel_links.yaml but agent 6 is raised by 0.03, so link 14
# is almost, not exactly, parallel to links 12 and 13: infinitesimally rigid (one component),
# with a small singular value of M. With a threshold above it (sextant analyze --sv-threshold
# 0.05) the segmentation of Fig. 4(a) comes back (Fig. 4(d)).
dimension: 2
positions:
  - [0, 0]
  - [0.3, 1]
  - [0, 2]
  - [-1, 1]
  - [3, 0]
  - [3.3, 1]
  - [3, 2.03]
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
