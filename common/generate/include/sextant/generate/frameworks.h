#pragma once
// Generated target formations for runs and analyses at scale (`sextant generate`): random
// rigid frameworks grown by Henneberg steps, lattices braced by diagonals, and rigid clusters
// joined rigidly. Every generator takes its seeded RNG explicitly (docs/architecture.md, "Conventions"), so a
// seed gives the same framework on every machine with the same standard library.

#include <random>

#include "sextant/model/scenario.h"

namespace sextant {

/// A random framework in R^d (d >= 2) with n >= d agents grown by Henneberg steps from the
/// complete graph on d agents, each agent at a uniform random point of [-1, 1]^d (drawn first,
/// all of them). Each new agent v first draws d distinct earlier agents; it joins them (type I,
/// vertex addition) unless, once d + 1 agents exist, a draw with probability `type_two` makes the
/// step of type II: a random edge (a, b) is removed and v joins a, b and d - 1 further distinct
/// agents (edge split). Both steps keep generic (distance) rigidity in every dimension, so the
/// graph has d n - d (d + 1) / 2 edges (2n - 3 in 2-D, 3n - 6 in 3-D) and is minimally rigid in
/// the distance sense. Independent random points are generic almost surely; infinitesimal
/// distance rigidity implies infinitesimal bearing rigidity (Zhao & Zelazo Thm 8, which in 2-D
/// makes them equivalent), so rank R = dn - d - 1 (Thm 4). In 3-D bearing rigidity needs fewer
/// edges, so these are rigid with edges to spare. Large frameworks may be badly conditioned
/// (lambda_{d+2} of Thm 11 near 0), since neighbours are drawn from all earlier agents, and
/// their sparse factorisations fill in (a random graph has no small separators).
Formation henneberg_framework(std::mt19937_64& rng, int d, int n, double type_two = 0.5);

/// n >= 3 agents of a square (d = 2) or cubic (d = 3) lattice of side w = ceil(n^(1/d)) and
/// spacing `spacing`, filled in index order (x fastest, then y, then z). Agent v at lattice point
/// x is joined to every earlier lattice point x - s, s in {0, 1}^d \ {0} (the axis neighbours and
/// the diagonals of each square and cube, "positive" direction), and, on the face x_0 = 0, to
/// x + e_0 - e_a for each axis a > 0 (an anti-diagonal). Each agent of a row above the first is
/// then pinned by two non-parallel bearings to earlier agents, and the first row is a side of
/// triangles with the second, so the framework is infinitesimally bearing rigid (triangles share
/// edges; Zhao & Zelazo Thm 4), however the last row or layer is filled.
Formation lattice_framework(int d, int n, double spacing = 1.0);

/// n agents in `clusters` >= 1 rigid pieces of about n / clusters agents each (at least d + 1):
/// piece c is a Henneberg framework (henneberg_framework) of [-1, 1]^d shifted by a random centre
/// of [-s, s]^d, s = 2 clusters^(1/d); piece c >= 1 is joined to a random earlier piece by
/// ceil((d + 1) / (d - 1)) edges (3 in 2-D, 2 in 3-D) between distinct random agents of the two.
/// A bearing between two rigid bodies removes d - 1 of their d + 1 relative degrees of freedom
/// (translation and scale; Zhao & Zelazo Sec. II), so at generic positions the joined framework
/// is infinitesimally bearing rigid.
Formation cluster_framework(std::mt19937_64& rng, int d, int n, int clusters,
                            double type_two = 0.5);

}  // namespace sextant
