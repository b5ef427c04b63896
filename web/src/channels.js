// The run's channels as the page reads them (the schemas are the recording's: docs/view.md).
// Each decoder takes the parsed JSON message and returns what the page draws.

// foxglove.PosesInFrame, frame `world`: one pose per agent, in agent order.
export function decodePoses(m) {
  return m.poses.map(({ position: p, orientation: o }) => ({
    p: [p.x, p.y, p.z || 0], q: [o.w, o.x, o.y, o.z],
  }));
}

function metadata(entity) {
  const out = {};
  for (const { key, value } of entity.metadata || []) out[key] = value;
  return out;
}

// foxglove.SceneUpdate: the formation's graph and target p*.
export function decodeFormation(m) {
  const entity = (m.entities || [])[0];
  if (!entity) return null;
  const meta = metadata(entity);
  const parse = (s, fallback) => { try { return s === undefined ? fallback : JSON.parse(s); } catch { return fallback; } };
  return {
    scenario: meta.scenario,
    dimension: Number(meta.dimension || 3),
    law: meta.law || "frameless",
    edges: parse(meta.edges, []),
    target: parse(meta.target_positions, null),
  };
}

export function decodeErrors(m) {
  return { step: m.step, bearing: m.bearing_error, sync: m.sync_error,
           publishedMs: m.published_ns !== undefined ? m.published_ns / 1e6 : undefined };
}

export function decodeStatus(m) {
  return { step: m.step, agents: m.agents || [] };
}

// foxglove.Log
export function decodeLog(m) {
  return { level: m.level, name: m.name || "", message: m.message || "" };
}
