// The run's channels as the page reads them: the schemas of the recording (common/record,
// channels.h; docs/view.md). Each decoder takes the parsed JSON message.

// serverInfo.metadata: the run's "sextant.run" metadata (scenario, mode, law, dimension,
// agents, edges, target as JSON text) and the view's source (live | replay).
export function decodeRun(metadata) {
  const parse = (s, fallback) => { try { return s === undefined ? fallback : JSON.parse(s); } catch { return fallback; } };
  return {
    source: metadata.source || "-",
    scenario: metadata.scenario || "",
    mode: metadata.mode || "",
    law: metadata.law || "frameless",
    dimension: Number(metadata.dimension || 3),
    agents: Number(metadata.agents || 0),
    edges: parse(metadata.edges, []),
    target: parse(metadata.target, null),  // normalised p*, [x, y, z] per agent
  };
}

// foxglove.PosesInFrame, frame `world`: one pose per agent, in agent order.
export function decodePoses(m) {
  return m.poses.map(({ position: p, orientation: o }) => ({
    p: [p.x, p.y, p.z], q: [o.w, o.x, o.y, o.z],
  }));
}

// foxglove.SceneUpdate of /formation: entities "agents", "edges" (a LINE_LIST indexing the
// agents' positions) and "target" (the ghost: p* at the formation's centroid, scale and mean
// attitude, a LINE_LIST over its points).
export function decodeFormation(m) {
  const entity = (id) => (m.entities || []).find((e) => e.id === id);
  const pairs = (indices) => {
    const out = [];
    for (let k = 0; k + 1 < indices.length; k += 2) out.push([indices[k], indices[k + 1]]);
    return out;
  };
  const edges = entity("edges"), target = entity("target");
  const edgeLine = edges && edges.lines[0];
  const ghostLine = target && target.lines[0];
  return {
    edges: edgeLine ? pairs(edgeLine.indices) : [],
    ghost: ghostLine ? ghostLine.points.map((p) => [p.x, p.y, p.z]) : null,
  };
}

// sextant.Errors
export function decodeErrors(m) {
  return { step: m.step, t: m.t, bearing: m.bearing_error, sync: m.sync_error };
}

// sextant.AgentStatus: one agent's life and counts, sent when they change.
export function decodeStatus(m) {
  return { agent: m.agent, state: m.state, reason: m.reason, late: m.late, stale: m.stale,
           missing: m.missing, t: m.t };
}

// foxglove.Log of an events.jsonl line (message: the line as written).
export function decodeLog(m) {
  let line = null;
  try { line = JSON.parse(m.message); } catch { line = null; }
  return { level: m.level, name: m.name || "", message: m.message || "", line };
}
