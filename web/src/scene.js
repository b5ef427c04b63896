// The 3-D view of the page (three.js): the agents with their body axes, the sensing edges
// coloured by their bearing error, the target ghost, an orbit camera (2-D formations flat,
// from above). Rendered on demand, as three.js recommends: a frame when something changed (a
// new pose, the camera moved, the canvas resized), none while nothing does; no allocation per
// frame, agent or edge.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { $, view } from "./state.js";
import { dist, edgeErrors, ghostPositions, rotateInto } from "./bearings.js";

// Software WebGL (SwiftShader in headless Chromium, llvmpipe): multisampling costs most of a
// frame there, and every pixel is drawn on the CPU. The page then draws without it and at one
// pixel per CSS pixel; ?antialias=0|1 overrides.
function webglRendererName() {
  try {
    const probe = document.createElement("canvas");
    const gl = probe.getContext("webgl2") || probe.getContext("webgl");
    if (!gl) return "";
    const info = gl.getExtension("WEBGL_debug_renderer_info");
    const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
    const lose = gl.getExtension("WEBGL_lose_context");
    if (lose) lose.loseContext();
    return name;
  } catch {
    return "";
  }
}
const rendererName = webglRendererName();
const software = /swiftshader|llvmpipe|softpipe|software/i.test(rendererName);
const asked = new URLSearchParams(location.search).get("antialias");
const antialias = asked === null ? !software : asked !== "0";
const pixelRatio = software ? 1 : Math.min(window.devicePixelRatio || 1, 2);
view.renderer = { name: rendererName, software, antialias, pixelRatio };

const canvas = $("canvas");
const renderer = new THREE.WebGLRenderer({ canvas, antialias });
renderer.setPixelRatio(pixelRatio);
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
let controls = null;
const grid = new THREE.GridHelper(20, 20, 0xbbbbbb, 0xdddddd);
grid.rotation.x = Math.PI / 2;
scene.add(grid);

const state = { n: 0, radius: 0.05, framed: false, dirty: true, halfSize: 0 };
let agentMesh = null, axes = null, edges = null, ghostMesh = null, ghostEdges = null;
let ghost = null, errors = null;  // Float64Arrays reused from frame to frame
const tmpMatrix = new THREE.Matrix4(), tmpQ = new THREE.Quaternion(), tmpV = new THREE.Vector3();
const tmpS = new THREE.Vector3(1, 1, 1), tmpColor = new THREE.Color(), axisEnd = new Float64Array(3);

// ---------------------------------------------------------------- drawing on demand
let frameRequested = false;
const hooks = { beforeFrame: () => {}, afterFrame: () => {} };

/// beforeFrame(): at the start of a frame (the newest pose parsed there); afterFrame(wall ms):
/// after it rendered.
export function onFrame(before, after) {
  hooks.beforeFrame = before;
  hooks.afterFrame = after;
}

export function requestRender() {
  if (frameRequested) return;
  frameRequested = true;
  requestAnimationFrame(frame);
}

/// The scene changed: redraw it; rebuild: the agents or edges changed in number.
export function sceneChanged(rebuild = false) {
  if (rebuild) state.n = -1;
  state.dirty = true;
  requestRender();
}

function frame() {
  try {
    hooks.beforeFrame();
    resize();
    if (state.dirty) {
      state.dirty = false;
      updateScene();
    }
    controls.update();
    renderer.render(scene, camera);
    view.frames += 1;
  } finally {
    // Whatever asked for a frame while this one was made is in it (and a frame that threw
    // does not stop the next).
    frameRequested = false;
  }
  hooks.afterFrame(performance.timeOrigin + performance.now());
}

function useControls() {
  if (controls) controls.dispose();
  controls = new OrbitControls(camera, canvas);
  controls.addEventListener("change", requestRender);
}
useControls();
new ResizeObserver(requestRender).observe(canvas);

// ---------------------------------------------------------------- the scene's objects
function disposeObject(o) {
  if (!o) return;
  scene.remove(o);
  o.geometry.dispose();
  o.material.dispose();
}

function lineSet(vertices, material, colours) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(vertices * 3), 3));
  if (colours) geometry.setAttribute("color", new THREE.BufferAttribute(colours, 3));
  const lines = new THREE.LineSegments(geometry, material);
  lines.frustumCulled = false;
  scene.add(lines);
  return lines;
}

function buildScene(n) {
  [agentMesh, axes, edges, ghostMesh, ghostEdges].forEach(disposeObject);
  state.n = n;
  const m = view.formation ? view.formation.edges.length : 0;
  const r = state.radius;
  // Spheres a few pixels to a few tens across: 12 x 8 segments look round there.
  agentMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(r, 12, 8),
    new THREE.MeshLambertMaterial({ color: 0x2b5c8a }), n);
  agentMesh.frustumCulled = false;
  scene.add(agentMesh);
  const axisColors = new Float32Array(n * 18);
  const rgb = [[0.85, 0.1, 0.1], [0.1, 0.65, 0.1], [0.1, 0.2, 0.9]];
  for (let i = 0; i < n; ++i) for (let a = 0; a < 3; ++a) for (let v = 0; v < 2; ++v) {
    axisColors.set(rgb[a], i * 18 + a * 6 + v * 3);
  }
  axes = lineSet(n * 6, new THREE.LineBasicMaterial({ vertexColors: true }), axisColors);
  edges = lineSet(m * 2, new THREE.LineBasicMaterial({ vertexColors: true }), new Float32Array(m * 6));
  ghostMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(r * 0.8, 10, 6),
    new THREE.MeshBasicMaterial({ color: 0x999999, transparent: true, opacity: 0.35 }), n);
  ghostMesh.frustumCulled = false;
  ghostMesh.count = 0;  // until there is a ghost
  scene.add(ghostMesh);
  ghostEdges = lineSet(m * 2, new THREE.LineDashedMaterial({
    color: 0x888888, dashSize: r * 1.5, gapSize: r, transparent: true, opacity: 0.6 }));
  // The dashes' distances along each segment (LineSegments.computeLineDistances, in place).
  ghostEdges.geometry.setAttribute("lineDistance", new THREE.BufferAttribute(new Float32Array(m * 2), 1));
  ghostEdges.geometry.setDrawRange(0, 0);
  state.framed = false;
}

export function useDimension(d) {
  const flat = d === 2;
  const wanted = flat ? orthographic : perspective;
  if (camera === wanted) return;
  camera = wanted;
  useControls();
  controls.enableRotate = !flat;
  state.framed = false;
  requestRender();
}

// Bearing error colour: log scale from 1e-4 (green) to 1 (red).
const ramp = [new THREE.Color(0x1a9850), new THREE.Color(0xfee08b), new THREE.Color(0xd73027)];
function errorColor(e, out) {
  const x = Math.min(1, Math.max(0, (Math.log10(Math.max(e, 1e-12)) + 4) / 4));
  if (x < 0.5) out.lerpColors(ramp[0], ramp[1], x * 2);
  else out.lerpColors(ramp[1], ramp[2], (x - 0.5) * 2);
  return out;
}

/// Agents and axes, edges and their colours, the ghost: from view.poses.
function updateScene() {
  const poses = view.poses, n = poses.length;
  if (n === 0) return;
  if (n !== state.n) {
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
    state.radius = 0.05 * (size > 0 ? size : 1);
    buildScene(n);
  }
  const axis = state.radius * 3;
  const ap = axes.geometry.attributes.position.array;
  for (let i = 0; i < n; ++i) {
    const { p, q } = poses[i];
    tmpQ.set(q[1], q[2], q[3], q[0]);
    tmpMatrix.compose(tmpV.set(p[0], p[1], p[2]), tmpQ, tmpS);
    agentMesh.setMatrixAt(i, tmpMatrix);
    for (let a = 0; a < 3; ++a) {
      rotateInto(q[0], q[1], q[2], q[3], a === 0 ? axis : 0, a === 1 ? axis : 0, a === 2 ? axis : 0, axisEnd, 0);
      const o = i * 18 + a * 6;
      ap[o] = p[0]; ap[o + 1] = p[1]; ap[o + 2] = p[2];
      ap[o + 3] = p[0] + axisEnd[0]; ap[o + 4] = p[1] + axisEnd[1]; ap[o + 5] = p[2] + axisEnd[2];
    }
  }
  agentMesh.instanceMatrix.needsUpdate = true;
  axes.geometry.attributes.position.needsUpdate = true;
  const f = view.formation;
  if (f && f.edges.length && f.edges.every(([i, j]) => i < n && j < n)) {
    errors = edgeErrors(f, poses, errors);
    view.edgeErrors = errors || [];
    const ep = edges.geometry.attributes.position.array, ec = edges.geometry.attributes.color.array;
    for (let k = 0; k < f.edges.length; ++k) {
      const [i, j] = f.edges[k], pi = poses[i].p, pj = poses[j].p, o = k * 6;
      ep[o] = pi[0]; ep[o + 1] = pi[1]; ep[o + 2] = pi[2];
      ep[o + 3] = pj[0]; ep[o + 4] = pj[1]; ep[o + 5] = pj[2];
      errorColor(errors ? errors[k] : 0, tmpColor);
      ec[o] = ec[o + 3] = tmpColor.r; ec[o + 1] = ec[o + 4] = tmpColor.g; ec[o + 2] = ec[o + 5] = tmpColor.b;
    }
    edges.geometry.attributes.position.needsUpdate = true;
    edges.geometry.attributes.color.needsUpdate = true;
    updateGhost(f, poses, n);
    let worst = 0;
    for (let k = 0; k < view.edgeErrors.length; ++k) worst = Math.max(worst, view.edgeErrors[k]);
    $("legend-max").textContent = `max ${worst.toExponential(2)}`;
  }
  if (!state.framed) frameCamera();
}

function updateGhost(f, poses, n) {
  ghost = ghostPositions(f, poses, ghost);
  let at = ghost;
  if (!at && view.ghost && view.ghost.length === n) {  // /formation's, without p* of the run
    at = new Float64Array(3 * n);
    view.ghost.forEach((g, i) => at.set(g, 3 * i));
  }
  if (!at) return;
  for (let i = 0; i < n; ++i) {
    tmpMatrix.makeTranslation(at[3 * i], at[3 * i + 1], at[3 * i + 2]);
    ghostMesh.setMatrixAt(i, tmpMatrix);
  }
  ghostMesh.count = n;
  ghostMesh.instanceMatrix.needsUpdate = true;
  const gp = ghostEdges.geometry.attributes.position.array;
  const gd = ghostEdges.geometry.attributes.lineDistance.array;
  for (let k = 0; k < f.edges.length; ++k) {
    const [i, j] = f.edges[k], o = k * 6;
    for (let c = 0; c < 3; ++c) { gp[o + c] = at[3 * i + c]; gp[o + 3 + c] = at[3 * j + c]; }
    gd[2 * k] = 0;
    gd[2 * k + 1] = Math.hypot(at[3 * j] - at[3 * i], at[3 * j + 1] - at[3 * i + 1], at[3 * j + 2] - at[3 * i + 2]);
  }
  ghostEdges.geometry.attributes.position.needsUpdate = true;
  ghostEdges.geometry.attributes.lineDistance.needsUpdate = true;
  ghostEdges.geometry.setDrawRange(0, 2 * f.edges.length);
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
    state.halfSize = size * 0.65;
  }
  grid.position.set(center.x, center.y, box.min.z);
  grid.scale.setScalar(Math.max(size / 10, 0.05));
  resize();
  controls.update();
  state.framed = !!target || poses.length > 0;
}

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) ||
      canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
  }
  const aspect = w / Math.max(h, 1);
  if (perspective.aspect !== aspect) {
    perspective.aspect = aspect;
    perspective.updateProjectionMatrix();
  }
  const half = state.halfSize || 2;
  if (orthographic.top !== half || orthographic.right !== half * aspect) {
    orthographic.left = -half * aspect; orthographic.right = half * aspect;
    orthographic.top = half; orthographic.bottom = -half;
    orthographic.updateProjectionMatrix();
  }
}

// What is on the canvas (for tests): the pixel at every agent's projected centre, whether it
// has the agents' colour (blue over red, as the lit sphere 0x2b5c8a and nothing else drawn),
// the number of distinct colours and the share of background pixels. The scene is drawn anew
// and read in the same task (the drawing buffer is not preserved from frame to frame).
view.pixelCheck = () => {
  resize();
  renderer.render(scene, camera);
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
