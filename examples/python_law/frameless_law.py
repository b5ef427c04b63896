#!/usr/bin/python3
"""An agent program whose law is written in Python: Zhao & Zelazo's frameless law (19) in numpy.

    v_i^b = -k   sum_j P(g_ij^b) (I + Q_i^T Q_j) g*_ij           (19a)
    w_i^b = -k_w vee( sum_j (Q_j^T Q_i - Q_i^T Q_j) )            (19b)

with P(g) = I - g g^T / |g|^2, Q_i^T Q_j = R_B_Bj (the relative attitude agent i senses) and
g_ij^b = g_B (the bearing in its body frame). S. Zhao and D. Zelazo, "Bearing rigidity and
almost global bearing-only formation stabilization", IEEE TAC 61(5), 2016.

    sextant run SCENARIO --agent-program examples/python_law/frameless_law.py

runs it as every agent (docs/python.md). Every neighbour of a round is computed at
once (the round's stacked arrays), and each sum is added term by term in the order the C++ law
(common/model/src/control.cpp) adds it, element-wise (no BLAS call, whose fused multiply-adds
would round differently), so that a lockstep run with this program equals one with
sextant-agent bit for bit: tests/python/test_python_law.py checks that.
"""
import numpy as np

import sextant
import sextant.agent


def vee(W):
    """The coordinates of a skew-symmetric W: 3 in 3-D, 1 in 2-D (Zhao & Zelazo (1))."""
    if W.shape[0] == 3:
        return 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    return np.array([0.5 * (W[1, 0] - W[0, 1])])


class FramelessLaw(sextant.agent.Controller):
    def __init__(self, spec):
        super().__init__(spec)
        if spec.law != "frameless":
            raise sextant.InputError("frameless_law.py implements law (19) only; the "
                                     f"scenario's control.law is {spec.law}")
        self.d = spec.dimension
        self.k = spec.gains.position
        self.k_w = spec.gains.orientation
        self.neighbours = [t.neighbour for t in spec.targets]
        self.row = {j: r for r, j in enumerate(self.neighbours)}
        self.G_star = np.array([t.g_star for t in spec.targets])  # row r: g*_ij of target r

    def command(self, round):
        # Every neighbour's numbers of the round at once: row j of g (k x d) and R (k x d x d)
        # is measurements[j] (round.g_B, round.R_B_Bj).
        neighbours = round.neighbours.tolist()
        G_star = (self.G_star if neighbours == self.neighbours
                  else self.G_star[[self.row[j] for j in neighbours]])
        g, R = round.g_B, round.R_B_Bj
        d = self.d
        # y = (I + Q_i^T Q_j) g*_ij, the product's columns added in order.
        Rg = R[:, :, 0] * G_star[:, 0:1]
        for c in range(1, d):
            Rg = Rg + R[:, :, c] * G_star[:, c:c + 1]
        y = G_star + Rg
        # P(g) y = y - g (g . y / |g|^2), the dot products added in index order.
        gy, gg = g[:, 0] * y[:, 0], g[:, 0] * g[:, 0]
        for c in range(1, d):
            gy = gy + g[:, c] * y[:, c]
            gg = gg + g[:, c] * g[:, c]
        P_y = y - g * (gy / gg)[:, None]
        # The sums over neighbours, in the order of the round.
        S = R.transpose(0, 2, 1) - R  # Q_j^T Q_i - Q_i^T Q_j per neighbour
        v, W = np.zeros(d), np.zeros((d, d))
        for j in range(len(neighbours)):
            v = v - P_y[j]  # (19a)
            W = W - S[j]    # (19b)
        return self.k * v, vee(W) * self.k_w


if __name__ == "__main__":
    sextant.agent.main(FramelessLaw)
