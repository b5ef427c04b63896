"""Sextant for Python: rigidity analysis, generated formations, scenarios, the reference
simulation and run records as numpy arrays, over the same C++ library as the `sextant` command
(docs/python.md). Control laws written in Python run as agent processes: sextant.agent.

    import sextant
    f = sextant.load_formation("deploy/formations/fig5_square_2d.yaml")
    a = sextant.analyze(f.positions, f.edges)
    a.infinitesimally_rigid, a["rank"], a.rigid_components
    run = sextant.simulate(sextant.load_scenario("deploy/scenarios/fig12_frameless_3d.yaml"))
    run.t, run.positions, run.attitudes, run.bearing_error
"""
import json
import os
import shutil
import tempfile

import numpy as np

_here = os.path.dirname(os.path.abspath(__file__))
# The data of share/sextant (profiles, scenarios, formations, plot scripts), found relative to
# the package as the programs find it relative to themselves: an installed prefix P has the
# package in P/lib/python3/dist-packages/sextant and the data in P/share/sextant, and the build
# tree mirrors that. SEXTANT_DATA_DIR, when set, says otherwise (docs/install.md).
_data = os.path.normpath(os.path.join(_here, "..", "..", "..", "..", "share", "sextant"))
if "SEXTANT_DATA_DIR" not in os.environ and os.path.isdir(_data):
    os.environ["SEXTANT_DATA_DIR"] = _data

from . import _sextant  # noqa: E402
from ._sextant import Formation, InputError, Scenario  # noqa: E402,F401

__all__ = ["InputError", "Formation", "Scenario", "Analysis", "Run", "load_formation",
           "formation", "analyze", "load_scenario", "simulate", "read_run", "data_dir", "plan_run",
           "generate", "agent"]


def data_dir():
    """The share/sextant directory the package uses (profiles, scenarios, formations)."""
    return os.environ.get("SEXTANT_DATA_DIR", _data)


class Record(dict):
    """A dict whose keys are also attributes (an analysis, a summary)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


class Analysis(Record):
    """The fields of `sextant analyze --json`, by key or attribute; components, interdependent
    sets and suggested edges as integer arrays."""


_INDEX_LISTS = ("rigid_components", "interdependent_sets")


def load_formation(path):
    """Reads a formation file, validated as `sextant analyze` validates it."""
    return _sextant.load_formation(os.fspath(path))


def formation(positions, edges, name="<arrays>"):
    """A formation from an (n, d) array of positions and an (m, 2) integer array of edges,
    validated exactly as a formation file is (InputError with the file's message, `name`
    standing for the file)."""
    positions = np.asarray(positions, dtype=float)
    edges = np.asarray(edges)
    if positions.ndim != 2:
        raise InputError(f"{name}: positions: expected an (n, d) array, got shape "
                         f"{positions.shape}")
    if edges.ndim != 2 or edges.shape[1:] != (2,):
        raise InputError(f"{name}: edges: expected an (m, 2) array, got shape {edges.shape}")
    if edges.size and not np.issubdtype(edges.dtype, np.integer):
        if not np.all(np.equal(np.mod(edges, 1), 0)):
            raise InputError(f"{name}: edges: agent indices must be integers")
    # The text of a formation file, in JSON (a subset of YAML): every double written by repr,
    # which reads back to the same double, so the C++ side sees exactly these numbers.
    text = json.dumps({"dimension": int(positions.shape[1]),
                       "positions": [[float(x) for x in row] for row in positions],
                       "edges": [[int(i), int(j)] for i, j in edges]})
    return _sextant.parse_formation_text(text, name)


def analyze(positions, edges=None, method="auto", suggest=True, sv_threshold=None,
            angle_tolerance=None):
    """The bearing rigidity of G(p): the same fields as `sextant analyze --json` (Zhao &
    Zelazo's rank tests, Tron et al.'s rigid components, edges to add). `positions` is an
    (n, d) array and `edges` an (m, 2) integer array, or `positions` is a Formation and `edges`
    None. Runs without the GIL; Ctrl-C raises KeyboardInterrupt at once."""
    f = positions if isinstance(positions, Formation) else formation(positions, edges)
    text = _sextant.analyze_json(f, method=method, suggest=suggest,
                                 sv_threshold=-1.0 if sv_threshold is None else sv_threshold,
                                 angle_tolerance=-1.0 if angle_tolerance is None
                                 else angle_tolerance)
    result = Analysis(json.loads(text))
    for key in _INDEX_LISTS:
        if key in result:
            result[key] = [np.asarray(c, dtype=np.int64) for c in result[key]]
    if "suggested_edges" in result:
        result["suggested_edges"] = np.asarray(result["suggested_edges"],
                                               dtype=np.int64).reshape(-1, 2)
    return result


def load_scenario(source, name="<dict>"):
    """A validated scenario: from a file's path, or from a dict holding what the file would
    (validated exactly like a file: InputError with the CLI's message, `name` standing for
    the file; a relative formation path is taken from the working directory)."""
    if isinstance(source, Scenario):
        return source
    if isinstance(source, dict):
        try:
            text = json.dumps(source)
        except (TypeError, ValueError) as error:
            raise InputError(f"{name}: not a scenario: {error}") from None
        # `name` names it in messages; a relative formation path is taken from the directory
        # of `name` (the working directory for "<dict>").
        return _sextant.parse_scenario_text(text, os.fspath(name))
    return _sextant.load_scenario(os.fspath(source))


class Run:
    """One run: what `sextant sim` or `sextant run` recorded, as arrays.

    t (T,), positions (T, n, d) (d <= 3; the first three coordinates above), attitudes
    (T, n, 4) unit quaternions (w, x, y, z) of R_W_Bi, bearing_error and sync_error (T,),
    summary (summary.json), events (events.jsonl), path (the run directory, or None)."""

    def __init__(self, t, positions, attitudes, errors, summary, events, path=None):
        self.t = t
        self.positions = positions
        self.attitudes = attitudes
        self.errors = errors
        self.bearing_error = errors[:, 1]
        self.sync_error = errors[:, 2]
        self.summary = Record(summary)
        self.events = events
        self.path = path

    @property
    def converged(self):
        return bool(self.summary.get("converged"))

    def __repr__(self):
        n = self.positions.shape[1] if self.positions.ndim == 3 else 0
        return (f"<sextant.Run {self.summary.get('scenario', '?')} "
                f"({self.summary.get('mode', '?')}): {len(self.t)} rows of {n} agents, "
                f"converged={self.converged}>")


def read_run(path):
    """Reads a run directory (trajectory.csv, errors.csv, summary.json, events.jsonl) into a
    Run, every number the double that was written. A run of `sextant run` reads as one of
    `sextant sim`."""
    path = os.fspath(path)
    if not os.path.isdir(path):
        raise InputError(f"{path}: not a run directory")
    summary_path = os.path.join(path, "summary.json")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except OSError as error:
        raise InputError(f"{summary_path}: cannot read: {error.strerror}") from None
    except ValueError as error:
        raise InputError(f"{summary_path}: not JSON: {error}") from None
    t, positions, attitudes = _sextant.read_trajectory(os.path.join(path, "trajectory.csv"))
    errors = _sextant.read_errors(os.path.join(path, "errors.csv"))
    if len(errors) != len(t):
        raise InputError(f"{path}: errors.csv has {len(errors)} rows, trajectory.csv "
                         f"{len(t)} times")
    d = int(summary.get("dimension", 3))
    if d < 3:
        positions = positions[:, :, :d].copy()
    events = []
    events_path = os.path.join(path, "events.jsonl")
    if os.path.exists(events_path):
        with open(events_path) as f:
            for number, line in enumerate(f, 1):
                if line.strip():
                    try:
                        events.append(json.loads(line))
                    except ValueError as error:
                        raise InputError(f"{events_path}:{number}: not JSON: {error}") from None
    return Run(t, positions, attitudes, errors, summary, events, path)


def simulate(scenario, out=None):
    """Runs the reference simulation of `sextant sim` (in process, without the GIL) and returns
    the Run: equal to what `sextant sim SCENARIO --out DIR` records, bit for bit. With `out`
    the run directory stays there, else it is removed. Ctrl-C stops it (KeyboardInterrupt)."""
    scenario = load_scenario(scenario)
    directory = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="sextant-sim-")
    try:
        _sextant.simulate_into(scenario, directory)
        run = read_run(directory)
        if out is None:
            run.path = None
        return run
    finally:
        if out is None:
            shutil.rmtree(directory, ignore_errors=True)


def plan_run(scenario, out="", mode="", domain=None, agent_program="", secure=False,
             discovery="auto", topics="auto", scheduling="auto", start_timeout_s=0.0):
    """The plan `sextant run SCENARIO` makes with these options (the scenario, the options and
    SEXTANT_DOMAIN resolved once, as the run resolves them): a dict of mode, domain, agents,
    discovery, topics, start_timeout_s, scheduling, profile_file,
    agent_program, run_id. Raises InputError where `sextant run` exits 2."""
    if not _sextant.have_agent:
        raise InputError("plan_run: this sextant was built without the DDS runtime")
    return Record(_sextant.plan_run(os.fspath(scenario), os.fspath(out), mode, domain,
                                    os.fspath(agent_program), secure, discovery, topics,
                                    scheduling, start_timeout_s))


from . import generate  # noqa: E402,F401
if _sextant.have_agent:
    from . import agent  # noqa: E402,F401
