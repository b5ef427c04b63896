# Tron et al. Fig. 2: a trapezoid (one 4-cycle in 2-D; flexible by Cor 12).
# The parallel sides are edges 0 (bottom) and 2 (top). The legs, edges 1 and 3, are
# interdependent: the only way to keep every bearing is to scale the legs together, while top
# and bottom change length independently. The legs share no agent, so they are not a rigid
# component (Cor 11): 4 single-edge components, interdependent sets {0} {1, 3} {2}.
# null(M) has dimension 2; rank deficiency 1; one diagonal makes it rigid.
dimension: 2
positions:
  - [0, 0]
  - [4, 0]
  - [3, 1.5]
  - [1, 1.5]
edges:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [3, 0]
