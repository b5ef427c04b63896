# Tron et al. Fig. 6 (topology is not enough): two triangles (edges 0-2 on agents 0,1,2 and
# 3-5 on agents 1,3,4) share agent 1 and scale independently: 2 components, null(M) dim 2.
# Adding edge [0, 3] closes a cycle whose M_cycle (Prop 13) has rank 2: rigid.
# Compare fig6_bowtie_aligned.yaml: same graph, agents 0, 1, 3 collinear.
dimension: 2
positions:
  - [0, 0]
  - [1, 0.2]
  - [0.6, 1]
  - [2, 0.3]
  - [1.6, 1.4]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 0]
  - [1, 3]
  - [3, 4]
  - [4, 1]
