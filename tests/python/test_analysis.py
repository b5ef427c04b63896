"""sextant.analyze against `sextant analyze --json` on every formation of the gallery, and the
generators against `sextant generate`'s files."""
import glob
import json
import os

import numpy as np
import pytest

import sextant
from conftest import FORMATIONS, sextant as run_cli

GALLERY = sorted(glob.glob(os.path.join(FORMATIONS, "*.yaml")))


def as_lists(analysis):
    """The analysis with its arrays back as the JSON's lists."""
    out = {}
    for key, value in analysis.items():
        if isinstance(value, np.ndarray):
            value = value.tolist()
        elif isinstance(value, list) and value and isinstance(value[0], np.ndarray):
            value = [c.tolist() for c in value]
        out[key] = value
    return out


def test_the_gallery_is_there():
    assert len(GALLERY) >= 10, GALLERY


@pytest.mark.parametrize("path", GALLERY, ids=os.path.basename)
def test_analyze_equals_the_cli_json(path):
    cli = json.loads(run_cli("analyze", path, "--json").stdout)
    f = sextant.load_formation(path)
    from_arrays = sextant.analyze(f.positions, f.edges)
    from_formation = sextant.analyze(f)
    assert as_lists(from_arrays) == cli
    assert as_lists(from_formation) == cli
    # Attribute and key access, components as index arrays.
    assert from_arrays.infinitesimally_rigid == cli["infinitesimally_rigid"]
    assert from_arrays["rank"] == cli["rank"]
    for component in from_arrays.rigid_components:
        assert component.dtype == np.int64
    assert sorted(np.concatenate(from_arrays.rigid_components).tolist()) == \
        sorted(sum(cli["rigid_components"], []))


def test_positions_and_edges_read_as_a_file_reads():
    f = sextant.load_formation(os.path.join(FORMATIONS, "fig5_square_2d.yaml"))
    g = sextant.formation(f.positions, f.edges)
    assert np.array_equal(g.positions, f.positions)
    assert np.array_equal(g.edges, f.edges)
    assert np.array_equal(g.bearings, f.bearings)  # computed by the same code, bit for bit
    assert g.positions.shape == (f.agents, 2)
    assert g.edges.shape == (len(f.edges), 2)


def test_analyze_options_reach_the_analysis():
    f = sextant.load_formation(os.path.join(FORMATIONS, "fig7_two_cliques_one_edge.yaml"))
    for method in ("dense", "sparse"):
        cli = json.loads(run_cli("analyze", f.source, "--json", "--method", method).stdout)
        assert as_lists(sextant.analyze(f, method=method)) == cli
    cli = json.loads(run_cli("analyze", f.source, "--json", "--no-suggest").stdout)
    assert as_lists(sextant.analyze(f, suggest=False)) == cli


@pytest.mark.parametrize("kind,args,cli_args", [
    ("henneberg", dict(n=40, d=3, seed=4), ["--agents", 40, "-d", 3, "--seed", 4]),
    ("henneberg", dict(n=25, d=2, seed=9, type_two=0.2),
     ["--agents", 25, "-d", 2, "--seed", 9, "--type-two", 0.2]),
    ("lattice", dict(n=30, d=3), ["--agents", 30, "-d", 3]),
    ("clusters", dict(n=60, d=2, clusters=3, seed=2),
     ["--agents", 60, "-d", 2, "--clusters", 3, "--seed", 2]),
])
def test_generators_equal_sextant_generate(work, kind, args, cli_args):
    out = work / f"{kind}.yaml"
    run_cli("generate", kind, *cli_args, "--out", out)
    made = getattr(sextant.generate, kind)(**args)
    assert made.text() == out.read_text()
    from_file = sextant.load_formation(out)
    assert np.array_equal(made.positions, from_file.positions)
    assert np.array_equal(made.edges, from_file.edges)
    assert sextant.analyze(made).infinitesimally_rigid
