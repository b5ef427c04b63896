// The page of `sextant view`: a Foxglove WebSocket client (foxglove.websocket.v1) of the
// server that serves it, drawing the channels of a run (docs/view.md):
//   /formation  foxglove.SceneUpdate  the graph and the target formation p*
//   /agents     foxglove.PosesInFrame the true poses, frame `world`
//   /errors     bearing and synchronisation errors     /status  the agents' table
//   /events     foxglove.Log          the event log
// Read-only: it subscribes and draws; a replay's play, pause, seek and speed go to
// /api/playback (the replay's clock, never the run).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import uPlot from "./vendor/uPlot.esm.js";
import { decodeRun, decodeFormation, decodePoses, decodeErrors, decodeStatus, decodeLog } from "./channels.js";

const $ = (id) => document.getElementById(id);

// What the page shows now, readable by tests and scripts (window.sextantView).
const view = {
  connected: false,
  mode: "-",           // live | replay
  scenario: "",
  step: null,
  t: null,
  agents: 0,
  frames: 0,           // frames rendered
  poses: [],           // [{p: [x, y, z], q: [w, x, y, z]}], world frame, by agent id
  formation: null,     // the run: {scenario, mode, law, dimension, agents, edges, target p*}
  ghost: null,         // the target formation where /formation places it, per agent
  edgeErrors: [],      // per edge, max of both ends of |g_ij - g*_ij| (the law's frame)
  bearing: [[], []],   // t, error
  sync: [[], []],
  events: [],
  statuses: [],        // /status by agent
  faults: new Map(),   // active scripted faults (fault_start .. fault_end of /events)
  renders: [],         // per /agents message: {logTime, received, rendered} (wall ms)
  playback: null,
};
window.sextantView = view;

// ---------------------------------------------------------------- the 3-D scene (three.js)
const canvas = $("canvas");
// ?antialias=0 for software rendering (SwiftShader in headless Chromium: multisampling costs
// most of a frame there).
const antialias = new URLSearchParams(location.search).get("antialias") !== "0";
const renderer = new THREE.WebGLRenderer({ canvas, antialias, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf8f8f6);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(3, 5, 8);
scene.add(sun);
const perspective = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
perspective.up.set(0, 0, 1);
perspective.position.set(4, -6, 4);
const orthographic = new THREE.OrthographicCamera(-1, 1, 1, -1, -1000, 1000);
orthographic.position.set(0, 0, 100);
let camera = perspective;
let controls = new OrbitControls(camera, canvas);
const grid = new THREE.GridHelper(20, 20, 0xbbbbbb, 0xdddddd);
grid.rotation.x = Math.PI / 2;
scene.add(grid);

const sceneState = { n: 0, radius: 0.05, framed: false, dirty: true };
let agentMesh = null, axes = null, edges = null, ghostMesh = null, ghostEdges = null;
const identity = new THREE.Matrix4();
const tmpMatrix = new THREE.Matrix4(), tmpQ = new THREE.Quaternion(), tmpV = new THREE.Vector3();
const tmpS = new THREE.Vector3();

function disposeObject(o) {
  if (!o) return;
  scene.remove(o);
  o.geometry.dispose();
  o.material.dispose();
}

function buildScene(n) {
  [agentMesh, axes, edges, ghostMesh, ghostEdges].forEach(disposeObject);
  sceneState.n = n;
  const m = view.formation ? view.formation.edges.length : 0;
  const r = sceneState.radius;
  agentMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(r, 16, 12),
    new THREE.MeshStandardMaterial({ color: 0x2b5c8a, roughness: 0.5 }), n);
  agentMesh.frustumCulled = false;
  scene.add(agentMesh);
  const axisColors = new Float32Array(n * 18);
  const rgb = [[0.85, 0.1, 0.1], [0.1, 0.65, 0.1], [0.1, 0.2, 0.9]];
  for (let i = 0; i < n; ++i) for (let a = 0; a < 3; ++a) for (let v = 0; v < 2; ++v) {
    axisColors.set(rgb[a], i * 18 + a * 6 + v * 3);
  }
  const axesGeometry = new THREE.BufferGeometry();
  axesGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(n * 18), 3));
  axesGeometry.setAttribute("color", new THREE.BufferAttribute(axisColors, 3));
  axes = new THREE.LineSegments(axesGeometry, new THREE.LineBasicMaterial({ vertexColors: true }));
  axes.frustumCulled = false;
  scene.add(axes);
  const edgeGeometry = new THREE.BufferGeometry();
  edgeGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(m * 6), 3));
  edgeGeometry.setAttribute("color", new THREE.BufferAttribute(new Float32Array(m * 6), 3));
  edges = new THREE.LineSegments(edgeGeometry, new THREE.LineBasicMaterial({ vertexColors: true }));
  edges.frustumCulled = false;
  scene.add(edges);
  ghostMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(r * 0.8, 12, 8),
    new THREE.MeshBasicMaterial({ color: 0x999999, transparent: true, opacity: 0.35 }), n);
  ghostMesh.frustumCulled = false;
  scene.add(ghostMesh);
  const ghostGeometry = new THREE.BufferGeometry();
  ghostGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(m * 6), 3));
  ghostEdges = new THREE.LineSegments(ghostGeometry, new THREE.LineDashedMaterial({
    color: 0x888888, dashSize: r * 1.5, gapSize: r, transparent: true, opacity: 0.6 }));
  ghostEdges.frustumCulled = false;
  scene.add(ghostEdges);
  ghostMesh.visible = ghostEdges.visible = true;
  sceneState.framed = false;
}

function useDimension(d) {
  const flat = d === 2;
  const wanted = flat ? orthographic : perspective;
  if (camera === wanted) return;
  controls.dispose();
  camera = wanted;
  controls = new OrbitControls(camera, canvas);
  controls.enableRotate = !flat;
  sceneState.framed = false;
}

// Bearing error colour: log scale from 1e-4 (green) to 1 (red).
const ramp = [new THREE.Color(0x1a9850), new THREE.Color(0xfee08b), new THREE.Color(0xd73027)];
function errorColor(e, out) {
  const x = Math.min(1, Math.max(0, (Math.log10(Math.max(e, 1e-12)) + 4) / 4));
  if (x < 0.5) out.lerpColors(ramp[0], ramp[1], x * 2);
  else out.lerpColors(ramp[1], ramp[2], (x - 0.5) * 2);
  return out;
}

function rotate(q, v) {  // q = [w, x, y, z] applied to v
  const [w, x, y, z] = q;
  const tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz),
          v[2] + w * tz + (x * ty - y * tx)];
}
const conj = (q) => [q[0], -q[1], -q[2], -q[3]];
function unit(a, b) {
  const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const l = Math.hypot(d[0], d[1], d[2]) || 1;
  return [d[0] / l, d[1] / l, d[2] / l];
}
const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

// The bearing error of edge (i, j) at both ends, in the frame of the run's law: body frames
// for the frameless law (19), g_ij in B_i = Q_i^T (p_j - p_i)/|p_j - p_i| against g*_ij; the
// world frame for the global law (8) (Zhao & Zelazo (3), the recorded bearing error's terms).
function edgeErrors() {
  const f = view.formation, poses = view.poses;
  if (!f || !f.target || poses.length < f.target.length) return [];
  return f.edges.map(([i, j]) => {
    const gStar = unit(f.target[i], f.target[j]);
    const g = unit(poses[i].p, poses[j].p);
    if (f.law === "global") return dist(g, gStar);
    const gi = rotate(conj(poses[i].q), g);
    const gj = rotate(conj(poses[j].q), [-g[0], -g[1], -g[2]]);
    return Math.max(dist(gi, gStar), dist(gj, [-gStar[0], -gStar[1], -gStar[2]]));
  });
}

// The ghost as /formation's "target" entity places it: p* (normalised: centroid 0, scale 1)
// at the formation's centroid c and scale s = sqrt(mean |p_i - c|^2), turned under law (19) by
// the agents' mean attitude (here the normalised sign-aligned mean of their quaternions, the
// recording's chordal mean to first order; the target converges to Q* p*), unturned under law
// (8). Computed from /agents, so that the page need not take /formation's large messages.
function ghostPositions() {
  const f = view.formation, poses = view.poses, n = poses.length;
  if (!f || !f.target || f.target.length !== n || n === 0) {
    return view.ghost && view.ghost.length === n ? view.ghost : null;
  }
  const c = [0, 0, 0];
  for (const { p } of poses) for (let k = 0; k < 3; ++k) c[k] += p[k] / n;
  let s = 0;
  for (const { p } of poses) s += dist(p, c) ** 2 / n;
  s = Math.sqrt(s);
  let q = [1, 0, 0, 0];
  if (f.law !== "global") {
    q = [0, 0, 0, 0];
    const q0 = poses[0].q;
    for (const { q: qi } of poses) {
      const sign = qi[0] * q0[0] + qi[1] * q0[1] + qi[2] * q0[2] + qi[3] * q0[3] < 0 ? -1 : 1;
      for (let k = 0; k < 4; ++k) q[k] += sign * qi[k];
    }
    const l = Math.hypot(...q) || 1;
    q = q.map((x) => x / l);
  }
  return f.target.map((t) => {
    const r = rotate(q, t);
    return [c[0] + s * r[0], c[1] + s * r[1], c[2] + s * r[2]];
  });
}
function updateScene() {
  const poses = view.poses, n = poses.length;
  if (n === 0) return;
  if (n !== sceneState.n) {
    // Sizes relative to the formation as it is now: its median edge, else its extent.
    const edgeList = view.formation ? view.formation.edges : [];
    const lengths = edgeList.filter(([i, j]) => i < n && j < n)
      .map(([i, j]) => dist(poses[i].p, poses[j].p)).sort((x, y) => x - y);
    let size = lengths.length ? lengths[lengths.length >> 1] : 0;
    if (!(size > 0)) {
      const box = new THREE.Box3();
      for (const { p } of poses) box.expandByPoint(tmpV.set(p[0], p[1], p[2]));
      size = box.getSize(new THREE.Vector3()).length() / Math.max(1, Math.sqrt(n));
    }
    sceneState.radius = 0.05 * (size > 0 ? size : 1);
    buildScene(n);
  }
  const r = sceneState.radius, axis = r * 3;
  const ap = axes.geometry.attributes.position.array;
  tmpS.set(1, 1, 1);
  for (let i = 0; i < n; ++i) {
    const { p, q } = poses[i];
    tmpQ.set(q[1], q[2], q[3], q[0]);
    tmpMatrix.compose(tmpV.set(p[0], p[1], p[2]), tmpQ, tmpS);
    agentMesh.setMatrixAt(i, tmpMatrix);
    for (let a = 0; a < 3; ++a) {
      const e = [0, 0, 0]; e[a] = axis;
      const d = rotate(q, e);
      ap.set([p[0], p[1], p[2], p[0] + d[0], p[1] + d[1], p[2] + d[2]], i * 18 + a * 6);
    }
  }
  agentMesh.instanceMatrix.needsUpdate = true;
  axes.geometry.attributes.position.needsUpdate = true;
  const f = view.formation;
  if (f && f.edges.length * 6 === edges.geometry.attributes.position.array.length) {
    view.edgeErrors = edgeErrors();
    const ep = edges.geometry.attributes.position.array, ec = edges.geometry.attributes.color.array;
    const color = new THREE.Color();
    f.edges.forEach(([i, j], k) => {
      if (i >= n || j >= n) return;
      ep.set([...poses[i].p, ...poses[j].p], k * 6);
      errorColor(view.edgeErrors[k] ?? 0, color);
      ec.set([color.r, color.g, color.b, color.r, color.g, color.b], k * 6);
    });
    edges.geometry.attributes.position.needsUpdate = true;
    edges.geometry.attributes.color.needsUpdate = true;
    const ghost = ghostPositions();
    if (ghost) {
      for (let i = 0; i < n; ++i) {
        tmpMatrix.makeTranslation(ghost[i][0], ghost[i][1], ghost[i][2]);
        ghostMesh.setMatrixAt(i, tmpMatrix);
      }
      ghostMesh.instanceMatrix.needsUpdate = true;
      const gp = ghostEdges.geometry.attributes.position.array;
      f.edges.forEach(([i, j], k) => gp.set([...ghost[i], ...ghost[j]], k * 6));
      ghostEdges.geometry.attributes.position.needsUpdate = true;
      ghostEdges.computeLineDistances();
    }
    const worst = view.edgeErrors.length ? Math.max(...view.edgeErrors) : 0;
    $("legend-max").textContent = `max ${worst.toExponential(2)}`;
  }
  if (!sceneState.framed) frameCamera();
}

function frameCamera() {
  const poses = view.poses;
  const box = new THREE.Box3();
  for (const { p } of poses) box.expandByPoint(tmpV.set(p[0], p[1], p[2]));
  const target = view.formation && view.formation.target;
  const center = box.getCenter(new THREE.Vector3());
  const size = Math.max(box.getSize(new THREE.Vector3()).length(), 1e-3);
  controls.target.copy(center);
  if (camera === perspective) {
    camera.position.copy(center).add(new THREE.Vector3(0.6, -1.1, 0.7).multiplyScalar(size * 1.2));
  } else {
    camera.position.set(center.x, center.y, 100);
    camera.zoom = 1;
    sceneState.halfSize = size * 0.65;
  }
  grid.position.set(center.x, center.y, box.min.z);
  grid.scale.setScalar(Math.max(size / 10, 0.05));
  camera.updateProjectionMatrix();
  controls.update();
  sceneState.framed = !!target || poses.length > 0;
}

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) ||
      canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
  }
  perspective.aspect = w / Math.max(h, 1);
  perspective.updateProjectionMatrix();
  const half = sceneState.halfSize || 2, aspect = w / Math.max(h, 1);
  orthographic.left = -half * aspect; orthographic.right = half * aspect;
  orthographic.top = half; orthographic.bottom = -half;
  orthographic.updateProjectionMatrix();
}

// What is on the canvas (for tests): the pixel at every agent's projected centre, whether it
// has the agents' colour (blue over red, as the lit sphere 0x2b5c8a and nothing else drawn),
// the number of distinct colours and the share of background pixels.
view.pixelCheck = () => {
  const w = canvas.width, h = canvas.height;
  const copy = document.createElement("canvas");
  copy.width = w; copy.height = h;
  const g = copy.getContext("2d");
  g.drawImage(canvas, 0, 0);
  const image = g.getImageData(0, 0, w, h).data;
  const at = (x, y) => { const k = 4 * (y * w + x); return [image[k], image[k + 1], image[k + 2]]; };
  const agents = view.poses.map(({ p }) => {
    const v = new THREE.Vector3(p[0], p[1], p[2]).project(camera);
    const x = Math.round((v.x + 1) / 2 * (w - 1)), y = Math.round((1 - v.y) / 2 * (h - 1));
    if (x < 0 || y < 0 || x >= w || y >= h) return { x, y, agentColour: false };
    const [r, gr, b] = at(x, y);
    return { x, y, rgb: [r, gr, b], agentColour: b > r + 25 && b >= gr && b < 235 };
  });
  const colours = new Set();
  let background = 0, samples = 0;
  for (let y = 0; y < h; y += 3) for (let x = 0; x < w; x += 3) {
    const [r, gr, b] = at(x, y);
    colours.add(((r >> 3) << 10) | ((gr >> 3) << 5) | (b >> 3));
    if (Math.abs(r - 0xf8) <= 2 && Math.abs(gr - 0xf8) <= 2 && Math.abs(b - 0xf6) <= 2) ++background;
    ++samples;
  }
  return { agents, distinctColours: colours.size, backgroundShare: background / samples };
};

const pendingRender = [];  // indices into view.renders of poses not yet drawn
let pendingFormation = null, formationParsed = 0, pendingAgents = null;
const formationText = new TextDecoder();
function animate() {
  requestAnimationFrame(animate);
  resize();
  if (pendingAgents) {
    const { data, logTime, received } = pendingAgents;
    pendingAgents = null;
    handlers["/agents"](JSON.parse(formationText.decode(new Uint8Array(data, 13))), logTime, received);
  }
  if (pendingFormation && performance.now() - formationParsed > 200) {
    const { data, logTime } = pendingFormation;
    pendingFormation = null;
    formationParsed = performance.now();
    handlers["/formation"](JSON.parse(formationText.decode(new Uint8Array(data, 13))), logTime);
  }
  if (sceneState.dirty) {
    updateScene();
    sceneState.dirty = false;
  }
  controls.update();
  renderer.render(scene, camera);
  view.frames += 1;
  if (pendingRender.length) {
    const now = performance.timeOrigin + performance.now();
    for (const k of pendingRender) view.renders[k].rendered = now;
    pendingRender.length = 0;
    if (view.renders.length > 20000) view.renders.splice(0, 10000);
  }
}
requestAnimationFrame(animate);

// ---------------------------------------------------------------- the plots (uPlot)
// Log scale: the series holds log10 of the error on a linear axis labelled in decades (uPlot's
// own log distribution loops on ranges of many decades with zeros in them).
function makePlot(el, label, color) {
  return new uPlot({
    width: 420, height: 150,
    scales: { x: { time: false }, y: { range: (u, min, max) => [Math.floor(Math.min(min, max - 1)), Math.ceil(max)] } },
    axes: [{ label: "t [s]", size: 30 },
           { size: 55, incrs: [1, 2, 5, 10], values: (u, v) => v.map((x) => (x == null ? "" : `1e${Math.round(x)}`)) }],
    series: [{}, { label, stroke: color, width: 1.5, points: { show: false } }],
    legend: { show: false },
    cursor: { show: false },
  }, [[], []], el);
}
const plots = { bearing: makePlot($("plot-bearing"), "bearing", "#c0392b"),
                sync: makePlot($("plot-sync"), "sync", "#2471a3") };
let plotsDirty = false;
setInterval(() => {
  if (!plotsDirty) return;
  plotsDirty = false;
  plots.bearing.setData(view.bearing);
  plots.sync.setData(view.sync);
}, 200);
const positive = (x) => Math.log10(x > 1e-17 ? x : 1e-17);  // an exact zero at the floor

// ---------------------------------------------------------------- tables
function renderStatus() {
  const body = $("agents-table").tBodies[0];
  const faults = new Map();
  for (const f of view.faults.values()) {
    if (f.agent === undefined) continue;
    faults.set(f.agent, [...(faults.get(f.agent) || []), f.kind]);
  }
  const global = [...view.faults.values()].filter((f) => f.agent === undefined).map((f) => `${f.kind} ${f.topic || ""}`.trim());
  const n = Math.max(view.agents, view.statuses.length);
  const rows = [];
  for (let i = 0; i < Math.min(n, 512); ++i) {
    const a = view.statuses[i] || { agent: i, state: "-", late: "-", missing: "-" };
    const active = [...(faults.get(i) || []), ...global].join(", ");
    const cls = a.state === "lost" ? "lost" : (a.late || a.missing || a.state === "frozen") ? "warn" : "";
    rows.push(`<tr class="${cls}"><td>${i}</td><td>${a.state}</td><td>${a.late}${a.stale ? ` (+${a.stale} stale)` : ""}</td>` +
              `<td>${a.missing}</td><td>${active}</td></tr>`);
  }
  body.innerHTML = rows.join("");
}
function renderEvents() {
  const body = $("events").tBodies[0];
  const last = view.events.slice(-300).reverse();
  body.innerHTML = last.map((e) =>
    `<tr class="${e.level >= 4 ? "bad" : e.level === 3 ? "warn" : ""}"><td>${e.t.toFixed(2)}</td>` +
    `<td>${e.name}</td><td>${e.message.replace(/&/g, "&amp;").replace(/</g, "&lt;")}</td></tr>`).join("");
}

// ---------------------------------------------------------------- readouts
const rtfWindow = [];
function readout() {
  $("step").textContent = view.step ?? "-";
  $("time").textContent = view.t === null ? "-" : view.t.toFixed(3);
  $("agents").textContent = view.agents;
  $("mode").textContent = view.mode;
  $("scenario").textContent = view.scenario;
}
setInterval(() => {
  // Real-time factor: simulated seconds per wall second over the last two seconds.
  if (rtfWindow.length >= 2) {
    const a = rtfWindow[0], b = rtfWindow[rtfWindow.length - 1];
    const wall = (b.wall - a.wall) / 1000;
    $("rtf").textContent = wall > 0.2 ? ((b.t - a.t) / wall).toFixed(2) : "-";
  }
  if (rtfWindow.length && performance.now() - rtfWindow[rtfWindow.length - 1].wall > 2000) {
    $("rtf").textContent = "0";
  }
}, 500);

// ---------------------------------------------------------------- the channels
function useRun(run) {
  view.formation = run;
  view.mode = run.source;
  view.scenario = run.scenario;
  useDimension(run.dimension);
  sceneState.n = -1;  // rebuild: edges and sizes changed
  sceneState.dirty = true;
  readout();
}

let renderStatusSoon = false;
setInterval(() => { if (renderStatusSoon) { renderStatusSoon = false; renderStatus(); } }, 250);

const handlers = {
  "/formation": (data) => {
    const f = decodeFormation(data);
    view.ghost = f.ghost;
    if (view.formation && !view.formation.edges.length && f.edges.length) {
      view.formation.edges = f.edges;
      sceneState.n = -1;
    }
    sceneState.dirty = true;
  },
  "/agents": (data, logTime, received) => {
    const poses = decodePoses(data);
    view.poses = poses;
    view.t = Number(logTime) / 1e9;
    if (poses.length !== view.agents) { view.agents = poses.length; renderStatusSoon = true; }
    rtfWindow.push({ wall: performance.now(), t: view.t });
    while (rtfWindow.length > 2 && rtfWindow[rtfWindow.length - 1].wall - rtfWindow[0].wall > 2000) {
      rtfWindow.shift();
    }
    view.renders.push({ logTime, received });
    pendingRender.push(view.renders.length - 1);
    sceneState.dirty = true;
    readout();
  },
  "/errors": (data, logTime) => {
    const e = decodeErrors(data);
    const t = Number(logTime) / 1e9;
    if (e.step !== undefined) view.step = e.step;
    const push = (series, value) => {
      const xs = series[0];
      if (xs.length && t <= xs[xs.length - 1]) {  // a seek back: keep what lies before t
        let k = xs.length; while (k > 0 && xs[k - 1] >= t) --k;
        series[0].length = k; series[1].length = k;
      }
      series[0].push(t); series[1].push(positive(value));
    };
    push(view.bearing, e.bearing);
    push(view.sync, e.sync);
    plotsDirty = true;
    readout();
  },
  "/status": (data) => {
    const s = decodeStatus(data);
    view.statuses[s.agent] = s;
    renderStatusSoon = true;
  },
  "/events": (data, logTime) => {
    const e = decodeLog(data);
    e.t = Number(logTime) / 1e9;
    while (view.events.length && view.events[view.events.length - 1].t > e.t) view.events.pop();
    view.events.push(e);
    const line = e.line || {};
    const key = `${line.kind}/${line.agent}/${line.topic}/${line.at}`;
    if (line.event === "fault_start") view.faults.set(key, line);
    if (line.event === "fault_end") view.faults.delete(key);
    renderStatusSoon = true;
    renderEvents();
  },
};

function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
  ws.binaryType = "arraybuffer";
  const bySubscription = new Map();
  let nextSubscription = 1;
  const text = new TextDecoder();
  ws.onopen = () => {
    view.connected = true;
    $("connection").textContent = "connected"; $("connection").className = "field ok";
  };
  ws.onclose = () => {
    view.connected = false;
    $("connection").textContent = "disconnected"; $("connection").className = "field bad";
    setTimeout(connect, 1000);
  };
  ws.onmessage = (event) => {
    if (typeof event.data === "string") {
      const m = JSON.parse(event.data);
      if (m.op === "serverInfo") {
        useRun(decodeRun(m.metadata || {}));
        $("playback").hidden = view.mode !== "replay";
      } else if (m.op === "advertise") {
        const subscriptions = [];
        for (const c of m.channels) {
          if (!handlers[c.topic] || c.encoding !== "json") continue;
          // /formation only when the run's metadata lacks the graph or the target (a live view
          // without its scenario): the page draws the rest from /agents.
          if (c.topic === "/formation" && view.formation && view.formation.target &&
              view.formation.edges.length) continue;
          const id = nextSubscription++;
          bySubscription.set(id, c.topic);
          subscriptions.push({ id, channelId: c.id });
        }
        ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
      } else if (m.op === "status") {
        console.warn("server:", m.message);
      }
      return;
    }
    const d = new DataView(event.data);
    if (d.getUint8(0) !== 1) return;  // time frames: the page's clock is the messages'
    const topic = bySubscription.get(d.getUint32(1, true));
    if (!topic) return;
    const logTime = d.getBigUint64(5, true);
    if (topic === "/agents") {
      // Drawn once a frame: only the newest pose of a frame is parsed (animate()).
      pendingAgents = { data: event.data, logTime, received: performance.timeOrigin + performance.now() };
      return;
    }
    if (topic === "/formation") {
      // One SceneUpdate per recorded row, large for many agents; the page needs only its ghost:
      // the newest is parsed, at most five times a second (animate()).
      pendingFormation = { data: event.data, logTime };
      return;
    }
    const payload = JSON.parse(text.decode(new Uint8Array(event.data, 13)));
    handlers[topic](payload, logTime);
  };
}
connect();

// ---------------------------------------------------------------- replay controls
async function playback(request) {
  const response = await fetch("/api/playback", request ? {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(request),
  } : {});
  if (!response.ok) throw new Error(await response.text());
  view.playback = await response.json();
  showPlayback();
  return view.playback;
}
window.sextantPlayback = playback;
let seeking = false;
function showPlayback() {
  const p = view.playback;
  if (!p) return;
  $("play").textContent = p.playing ? "pause" : "play";
  if (!seeking) {
    const span = p.end - p.start;
    $("seek").value = span > 0 ? Math.round(((p.t - p.start) / span) * 1000) : 0;
  }
  $("seek-time").textContent = `${p.t.toFixed(2)} / ${p.end.toFixed(2)} s`;
}
$("play").onclick = () => playback({ op: view.playback && view.playback.playing ? "pause" : "play" });
$("speed").onchange = () => playback({ op: "speed", speed: Number($("speed").value) });
$("seek").oninput = () => { seeking = true; };
$("seek").onchange = () => {
  seeking = false;
  const p = view.playback;
  if (!p) return;
  playback({ op: "seek", t: p.start + (Number($("seek").value) / 1000) * (p.end - p.start) });
};
setInterval(() => { if (view.mode === "replay") playback().catch(() => {}); }, 500);
