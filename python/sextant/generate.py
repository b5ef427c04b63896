"""Generated target formations, as `sextant generate` makes them (the same seed gives the same
framework): random Henneberg frameworks, braced lattices, rigid clusters joined rigidly. Each
returns a sextant.Formation (positions (n, d), edges (m, 2), bearings (m, d))."""
from . import _sextant


def henneberg(n, d=3, seed=1, type_two=0.5):
    """n agents in R^d grown by Henneberg steps (vertex additions and, with probability
    `type_two`, edge splits): `sextant generate henneberg --agents n --dimension d --seed s`."""
    return _sextant.henneberg(int(n), int(d), int(seed), float(type_two))


def lattice(n, d=3, spacing=1.0):
    """n agents of a square (d = 2) or cubic (d = 3) lattice braced by diagonals:
    `sextant generate lattice`."""
    return _sextant.lattice(int(n), int(d), float(spacing))


def clusters(n, d=3, clusters=4, seed=1, type_two=0.5):
    """n agents in `clusters` rigid Henneberg pieces joined rigidly: `sextant generate
    clusters`."""
    return _sextant.clusters(int(n), int(d), int(clusters), int(seed), float(type_two))
