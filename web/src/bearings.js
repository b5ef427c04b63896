// The formation's geometry as the page draws it, without allocating per agent or edge: the
// bearing error of every edge and the target ghost, from the poses of /agents and the run's
// target p* (docs/view.md).

/// v rotated by the unit quaternion (w, x, y, z) (q v q^-1), written into out at offset o.
export function rotateInto(w, x, y, z, vx, vy, vz, out, o) {
  const tx = 2 * (y * vz - z * vy), ty = 2 * (z * vx - x * vz), tz = 2 * (x * vy - y * vx);
  out[o] = vx + w * tx + (y * tz - z * ty);
  out[o + 1] = vy + w * ty + (z * tx - x * tz);
  out[o + 2] = vz + w * tz + (x * ty - y * tx);
}

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const g = new Float64Array(3), gStar = new Float64Array(3), gi = new Float64Array(3),
      gj = new Float64Array(3);

/// out[k] = the bearing error of edge k = (i, j) at both ends, in the frame of the run's law:
/// body frames for the frameless law (19), g_ij in B_i = Q_i^T (p_j - p_i)/|p_j - p_i| against
/// g*_ij; the world frame for the global law (8) (Zhao & Zelazo (3), the recorded bearing
/// error's terms). Returns out (a Float64Array of the edges' count), or null without p*.
export function edgeErrors(formation, poses, out) {
  const f = formation;
  if (!f || !f.target || poses.length < f.target.length) return null;
  const m = f.edges.length;
  if (!out || out.length !== m) out = new Float64Array(m);
  for (let k = 0; k < m; ++k) {
    const [i, j] = f.edges[k];
    const ti = f.target[i], tj = f.target[j], pi = poses[i].p, pj = poses[j].p;
    let sx = tj[0] - ti[0], sy = tj[1] - ti[1], sz = tj[2] - ti[2];
    const ls = Math.hypot(sx, sy, sz) || 1;
    gStar[0] = sx / ls; gStar[1] = sy / ls; gStar[2] = sz / ls;
    sx = pj[0] - pi[0]; sy = pj[1] - pi[1]; sz = pj[2] - pi[2];
    const l = Math.hypot(sx, sy, sz) || 1;
    g[0] = sx / l; g[1] = sy / l; g[2] = sz / l;
    if (f.law === "global") { out[k] = dist(g, gStar); continue; }
    const qi = poses[i].q, qj = poses[j].q;
    // Q_i^T g: rotation by the conjugate quaternion.
    rotateInto(qi[0], -qi[1], -qi[2], -qi[3], g[0], g[1], g[2], gi, 0);
    rotateInto(qj[0], -qj[1], -qj[2], -qj[3], -g[0], -g[1], -g[2], gj, 0);
    const ei = Math.hypot(gi[0] - gStar[0], gi[1] - gStar[1], gi[2] - gStar[2]);
    const ej = Math.hypot(gj[0] + gStar[0], gj[1] + gStar[1], gj[2] + gStar[2]);
    out[k] = Math.max(ei, ej);
  }
  return out;
}

/// The ghost as /formation's "target" entity places it: p* (normalised: centroid 0, scale 1)
/// at the formation's centroid c and scale s = sqrt(mean |p_i - c|^2), turned under law (19) by
/// the agents' mean attitude (here the normalised sign-aligned mean of their quaternions, the
/// recording's chordal mean to first order; the target converges to Q* p*), unturned under law
/// (8). Computed from /agents, so that the page need not take /formation's large messages.
/// Writes x, y, z per agent into out (a Float64Array of 3 n, made when it is not) and returns
/// it; null without p* for these poses.
export function ghostPositions(formation, poses, out) {
  const f = formation, n = poses.length;
  if (!f || !f.target || f.target.length !== n || n === 0) return null;
  if (!out || out.length !== 3 * n) out = new Float64Array(3 * n);
  let cx = 0, cy = 0, cz = 0;
  for (let i = 0; i < n; ++i) { const p = poses[i].p; cx += p[0] / n; cy += p[1] / n; cz += p[2] / n; }
  let s = 0;
  for (let i = 0; i < n; ++i) {
    const p = poses[i].p;
    s += ((p[0] - cx) ** 2 + (p[1] - cy) ** 2 + (p[2] - cz) ** 2) / n;
  }
  s = Math.sqrt(s);
  const q = [1, 0, 0, 0];
  if (f.law !== "global") {
    q[0] = 0;
    const q0 = poses[0].q;
    for (let i = 0; i < n; ++i) {
      const qi = poses[i].q;
      const sign = qi[0] * q0[0] + qi[1] * q0[1] + qi[2] * q0[2] + qi[3] * q0[3] < 0 ? -1 : 1;
      for (let k = 0; k < 4; ++k) q[k] += sign * qi[k];
    }
    const l = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
    for (let k = 0; k < 4; ++k) q[k] /= l;
  }
  for (let i = 0; i < n; ++i) {
    const t = f.target[i];
    rotateInto(q[0], q[1], q[2], q[3], t[0], t[1], t[2], out, 3 * i);
    out[3 * i] = cx + s * out[3 * i];
    out[3 * i + 1] = cy + s * out[3 * i + 1];
    out[3 * i + 2] = cz + s * out[3 * i + 2];
  }
  return out;
}

export { dist };
