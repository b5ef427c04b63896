// The numbers of `sextant view` (docs/performance.md, "View"); each with its baseline in the
// same run. Usage (from the build tree; DDS ones under the machine's DDS lock):
//   node web/test/bench_view.mjs seek    --sextant build/coordinator/sextant --work /tmp/vb
//   node web/test/bench_view.mjs fps     --sextant ... --work ... [--before DIR] [--repeat K] [--seconds S]
//   node web/test/bench_view.mjs latency --sextant ... --work ... --domain 93
//   node web/test/bench_view.mjs cost    --sextant ... --work ... --domain 93 [--runs 3]
import { chromium } from "playwright-core";
import { execFileSync } from "node:child_process";
import { mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from "node:fs";
import { tmpdir, loadavg } from "node:os";
import { join } from "node:path";
import { args, check, playback, sleep, startRun, startView, stopView, waitFor } from "./common.mjs";

const chromiumArgs = ["--headless=new", "--no-sandbox", "--use-angle=swiftshader",
  "--enable-unsafe-swiftshader", "--disable-gpu-sandbox", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--no-first-run"];
const [what] = process.argv.splice(2, 1);
const a = args();
const work = a.work || mkdtempSync(join(tmpdir(), "sextant-view-bench-"));
mkdirSync(work, { recursive: true });
const sextant = (...argv) => execFileSync(a.sextant, argv, { stdio: ["ignore", "pipe", "inherit"] }).toString();
const load = () => loadavg().map((x) => x.toFixed(2)).join(" ");
const quantile = (xs, q) => { const s = [...xs].sort((x, y) => x - y); return s[Math.min(s.length - 1, Math.floor(q * s.length))]; };

/// A generated formation's recorded sim run: n agents, `duration` s of dt 0.01.
/// recordEvery: integration.record_every (default: the scenario's own, which records at most
/// about 200 000 rows).
function recordedRun(name, agents, duration, dimension = 3, recordEvery = null) {
  const dir = join(work, name);
  sextant("generate", "henneberg", "--agents", String(agents), "--dimension", String(dimension), "--seed", "3",
          "--out", join(work, `${name}.formation.yaml`), "--scenario", join(work, `${name}.yaml`),
          "--duration", String(duration));
  if (recordEvery) {
    const yaml = join(work, `${name}.yaml`), text = readFileSync(yaml, "utf8");
    const edited = text.replace(/integration: \{([^}]*)\}/, `integration: {$1, record_every: ${recordEvery}}`);
    check(edited !== text, `${yaml}: no integration line to add record_every to`);
    writeFileSync(yaml, edited);
  }
  sextant("sim", join(work, `${name}.yaml`), "--out", dir, "--quiet", "--no-plot");
  return dir;
}

async function openPage(url, query = "") {
  const profile = mkdtempSync(join(tmpdir(), "sextant-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium", headless: true, args: chromiumArgs,
    viewport: { width: 1280, height: 720 }, ignoreDefaultArgs: ["--headless"],
  });
  const page = await context.newPage();
  await page.goto(url + query);
  return { page, close: async () => { await context.close(); rmSync(profile, { recursive: true, force: true }); } };
}

async function seek() {
  for (const [name, agents, duration] of [["seek_1e4", 10, 10], ["seek_1e5", 10, 100]]) {
    const dir = recordedRun(name, agents, duration);
    const rows = readFileSync(join(dir, "trajectory.csv"), "utf8").split("\n").length - 2;
    const view = await startView(a.sextant, [dir]);
    const state = await playback(view.url);
    const server = [], client = [];
    for (let k = 0; k < 30; ++k) {
      const t = state.start + ((k * 0.618034) % 1) * (state.end - state.start);
      const started = performance.now();
      const s = await playback(view.url, { op: "seek", t });
      client.push(performance.now() - started);
      server.push(s.last_seek_ms);
    }
    await stopView(view);
    console.log(`seek ${name}: ${rows} rows, run.mcap ${(statSync(join(dir, "run.mcap")).size / 1e6).toFixed(1)} MB: ` +
      `server p50 ${quantile(server, 0.5).toFixed(1)} ms max ${Math.max(...server).toFixed(1)} ms; ` +
      `HTTP round trip p50 ${quantile(client, 0.5).toFixed(1)} ms max ${Math.max(...client).toFixed(1)} ms (30 seeks; load ${load()})`);
  }
}

// ---------------------------------------------------------------- fps
// Frames per second of the page beside the floor of this machine, all in the same run, the
// same headless Chromium, the same flags and the same canvas size (the page's scene canvas):
//   raf          a bare requestAnimationFrame loop, no WebGL: the browser's frame clock;
//   webgl        a bare page with a three.js WebGLRenderer (the page's options) drawing an
//                empty scene every animation frame: what software WebGL can do at all;
//   view N       the page of `sextant view` replaying an N-agent run at 1x (recorded every
//                other step: 50 poses/s offered, above the 30 frames/s asked);
//   before view  the same with the page's files of --before DIR (e.g. an older web/src),
//                served in place of the view's own: before and after in one run.
// Every row counts the frames the page drew (bare pages: every animation frame; the view: its
// renders, window.sextantView.frames) and the poses it drew, and times the page's own work in
// its animation-frame callbacks (performance.now() around each, by an init script).
// --flags vsync|uncapped|vsync,uncapped (default vsync): the bench's Chromium flags as they are
// (vsync: Chromium's 60 Hz frame clock) or with --disable-gpu-vsync --disable-frame-rate-limit
// (not an honest rate with SwiftShader: its draw threads then do next to nothing, the display
// compositor swaps no frame, and the renderer's frames are counted undrawn; docs/performance.md).
// --repeat K: the rows K times over, interleaved, and their medians.
const flagSets = { vsync: chromiumArgs,
                   uncapped: [...chromiumArgs, "--disable-gpu-vsync", "--disable-frame-rate-limit"] };

// Bare pages, served by page.route() at the view's origin (the three.js of the view's vendor/).
const barePages = {
  "bench/raf.html": `<!doctype html><meta charset="utf-8"><body style="margin:0">
<canvas id="canvas" style="display:block"></canvas><script>
const q = new URLSearchParams(location.search), c = document.getElementById("canvas");
c.style.width = q.get("w") + "px"; c.style.height = q.get("h") + "px";
window.bench = { frames: 0 };
function frame() { requestAnimationFrame(frame); window.bench.frames += 1; }
requestAnimationFrame(frame);
</script>`,
  "bench/webgl.html": `<!doctype html><meta charset="utf-8"><body style="margin:0">
<canvas id="canvas" style="display:block"></canvas>
<script type="importmap">{ "imports": { "three": "../vendor/three.module.js" } }</script>
<script type="module">
import * as THREE from "three";
const q = new URLSearchParams(location.search), canvas = document.getElementById("canvas");
canvas.style.width = q.get("w") + "px"; canvas.style.height = q.get("h") + "px";
const renderer = new THREE.WebGLRenderer({ canvas, antialias: q.get("antialias") !== "0",
                                           preserveDrawingBuffer: q.get("preserve") === "1" });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 1));
renderer.setSize(Number(q.get("w")), Number(q.get("h")), false);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf8f8f6);
const camera = new THREE.PerspectiveCamera(45, Number(q.get("w")) / Number(q.get("h")), 0.01, 1000);
window.bench = { frames: 0 };
function frame() { requestAnimationFrame(frame); renderer.render(scene, camera); window.bench.frames += 1; }
requestAnimationFrame(frame);
</script>`,
};

// In every page before its scripts: each animation-frame callback timed (the page's own work).
const timeFrames = () => {
  const raf = window.requestAnimationFrame.bind(window);
  const work = { callbacks: 0, ms: 0, max: 0, samples: [] };
  window.benchWork = work;
  window.requestAnimationFrame = (callback) => raf((t) => {
    const started = performance.now();
    try { callback(t); } finally {
      const ms = performance.now() - started;
      work.callbacks += 1; work.ms += ms; work.max = Math.max(work.max, ms);
      if (work.samples.length < 20000) work.samples.push(ms);
    }
  });
};

/// CPU time (ms, user + system) of the Chromium of `profile` by process type (gpu-process,
/// renderer, browser, utility...), from /proc: software WebGL (SwiftShader) renders on worker
/// threads of the GPU process that Chromium's own trace does not show.
const clockTicks = Number(execFileSync("getconf", ["CLK_TCK"]).toString());
function chromiumCpu(profile) {
  const out = {};
  for (const pid of readdirSync("/proc").filter((d) => /^\d+$/.test(d))) {
    try {
      const cmdline = readFileSync(`/proc/${pid}/cmdline`, "utf8");
      if (!cmdline.includes(profile)) continue;
      const type = (/--type=([a-z-]+)/.exec(cmdline) || [null, "browser"])[1];
      const stat = readFileSync(`/proc/${pid}/stat`, "utf8");
      const fields = stat.slice(stat.lastIndexOf(")") + 2).split(" ");
      out[type] = (out[type] || 0) + ((Number(fields[11]) + Number(fields[12])) * 1000) / clockTicks;
    } catch { /* a process that ended */ }
  }
  return out;
}

/// The page's scripts and style from `dir` in place of the view's own (vendor/ aside), and the
/// bench pages.
async function servePageFrom(page, origin, dir) {
  await page.route(`${origin}**`, (route) => {
    const path = new URL(route.request().url()).pathname.replace(/^\//, "") || "index.html";
    if (barePages[path]) return route.fulfill({ contentType: "text/html", body: barePages[path] });
    // The document itself always from the view (Chromium's local network access checks block
    // the WebSocket to 127.0.0.1 of a document fulfilled here): `dir` gives its scripts and style.
    if (!dir || path.startsWith("vendor/") || path.startsWith("api/") || !/\.(js|css)$/.test(path)) {
      return route.continue();
    }
    const types = { html: "text/html", js: "text/javascript", css: "text/css" };
    const file = join(dir, path);
    try {
      return route.fulfill({ contentType: types[path.split(".").pop()] || "application/octet-stream",
                             body: readFileSync(file) });
    } catch { return route.continue(); }
  });
}

async function fps() {
  const seconds = Number(a.seconds || 10);
  const flags = (a.flags || "vsync").split(",");
  const repeats = Number(a.repeat || 1);
  for (const f of flags) check(flagSets[f], `--flags ${f}: one of ${Object.keys(flagSets).join(", ")}`);
  // Recorded every other step: 50 poses/s at 1x, more than the page is asked to draw.
  const runs = { 8: recordedRun("fps_8", 8, Number(a.duration || 60), 3, 2),
                 256: recordedRun("fps_256", 256, Number(a.duration || 60), 3, 2) };
  const offered = {};
  for (const [n, dir] of Object.entries(runs)) {
    const rows = new Set(readFileSync(join(dir, "trajectory.csv"), "utf8").split("\n").slice(1)
                           .map((l) => l.split(",")[0]).filter((t) => t !== "")).size;
    offered[n] = rows / Number(a.duration || 60);
  }
  // The page's own and, with --before DIR, the older page's: each with multisampling as it
  // chooses and the other way (?antialias=1 for this page, which leaves it off on software
  // WebGL; ?antialias=0 for the older, which had it on).
  const cases = [{ name: "raf", bare: "bench/raf.html", query: "" },
                 { name: "webgl", bare: "bench/webgl.html", query: "&antialias=1" },
                 { name: "webgl antialias=0", bare: "bench/webgl.html", query: "&antialias=0" }];
  for (const [label, dir, other] of [...(a.before ? [["before ", a.before, "?antialias=0"]] : []), ["", null, "?antialias=1"]]) {
    cases.push({ name: `${label}view 8`, agents: 8, dir, query: "" });
    cases.push({ name: `${label}view 256`, agents: 256, dir, query: "" });
    cases.push({ name: `${label}view 256 ${other}`, agents: 256, dir, query: other });
  }
  const results = [];
  if (a.before) {  // the document comes from the view (servePageFrom): it must be the older one's
    const view = await startView(a.sextant, [runs[8]]);
    const served = await (await fetch(view.url)).text();
    await stopView(view);
    check(served === readFileSync(join(a.before, "index.html"), "utf8"),
          `--before ${a.before}: its index.html differs from the view's, which the bench serves for both`);
  }
  let canvas = null;
  for (let repeat = 0; repeat < repeats; ++repeat) for (const flag of flags) {
    for (const c of cases) {
      const agents = c.agents || 8;
      const view = await startView(a.sextant, [runs[agents], "--play"]);
      const profile = mkdtempSync(join(tmpdir(), "sextant-chromium-"));
      const context = await chromium.launchPersistentContext(profile, {
        executablePath: "/usr/bin/chromium", headless: true, args: flagSets[flag],
        viewport: { width: 1280, height: 720 }, ignoreDefaultArgs: ["--headless"],
      });
      try {
        const page = await context.newPage();
        await page.addInitScript(timeFrames);
        await servePageFrom(page, view.url, c.dir);
        if (!canvas) {  // the page's scene canvas, in CSS pixels: the size of every row
          await page.goto(view.url);
          await waitFor("the page's canvas", () => page.evaluate(() => window.sextantView && window.sextantView.frames > 0), 60000, 100);
          canvas = await page.evaluate(() => { const c = document.getElementById("canvas"); return { w: c.clientWidth, h: c.clientHeight }; });
        }
        const counter = c.bare ? "window.bench.frames" : "window.sextantView.frames";
        const posesDrawn = c.bare ? "0" : "window.sextantView.renders.filter((r) => r.rendered !== undefined).length";
        await page.goto(c.bare ? `${view.url}${c.bare}?w=${canvas.w}&h=${canvas.h}${c.query}` : `${view.url}${c.query}`);
        await waitFor(`${c.name} drawing`, () => page.evaluate(c.bare ? "window.bench && window.bench.frames > 10"
          : `window.sextantView && window.sextantView.agents === ${agents} && window.sextantView.frames > 10`), 60000, 100);
        const sample = () => page.evaluate(`[${counter}, ${posesDrawn}, performance.now(), window.benchWork.callbacks, window.benchWork.ms, window.benchWork.samples.length]`);
        const s0 = await sample(), cpu0 = chromiumCpu(profile);
        await sleep(seconds * 1000);
        const s1 = await sample(), cpu1 = chromiumCpu(profile);
        const work = await page.evaluate(([from, to]) => window.benchWork.samples.slice(from, to), [s0[5], s1[5]]);
        const wall = (s1[2] - s0[2]) / 1000;
        const chose = c.bare ? null : await page.evaluate(() => window.sextantView.renderer);
        const r = { flag, name: c.name, agents: c.agents, frames: (s1[0] - s0[0]) / wall, poses: (s1[1] - s0[1]) / wall,
                    callbacks: (s1[3] - s0[3]) / wall, workMs: (s1[4] - s0[4]) / Math.max(1, s1[0] - s0[0]),
                    workP50: quantile(work, 0.5), busy: (s1[4] - s0[4]) / (wall * 1000), load: load() };
        const drawn = Math.max(1, s1[0] - s0[0]), cpu = (type) => ((cpu1[type] || 0) - (cpu0[type] || 0)) / drawn;
        r.gpuMs = cpu("gpu-process"); r.rendererMs = cpu("renderer");
        r.allMs = Object.keys(cpu1).reduce((sum, type) => sum + cpu(type), 0);
        results.push(r);
        console.log(`fps [${flag}] ${r.name}: ${r.frames.toFixed(1)} frames/s` +
          (c.bare ? "" : `, ${r.poses.toFixed(1)} poses drawn/s of ${offered[agents].toFixed(0)} offered`) +
          `; the page's work ${r.workMs.toFixed(2)} ms a frame drawn (p50 of callbacks ${r.workP50.toFixed(2)} ms, ` +
          `${(r.busy * 100).toFixed(0)} % of the wall time), ${r.callbacks.toFixed(1)} animation frames/s; ` +
          `CPU a frame drawn: GPU process ${r.gpuMs.toFixed(1)} ms, renderer ${r.rendererMs.toFixed(1)} ms, all of Chromium ${r.allMs.toFixed(1)} ms; ` +
          `canvas ${canvas.w}x${canvas.h}, ${wall.toFixed(1)} s` + (chose ? `; the page chose ${JSON.stringify(chose)}` : "") + ` (load ${r.load})`);
      } finally {
        await context.close();
        rmSync(profile, { recursive: true, force: true });
        await stopView(view);
      }
    }
  }
  // Medians over the repeats, and ratios to the floor of the same run and flags.
  const median = (xs) => { const v = [...xs].sort((x, y) => x - y); return v.length % 2 ? v[v.length >> 1] : (v[v.length / 2 - 1] + v[v.length / 2]) / 2; };
  for (const flag of flags) {
    const of = (name, key) => median(results.filter((r) => r.flag === flag && r.name === name).map((r) => r[key]));
    const rafFps = of("raf", "frames"), glFps = of("webgl antialias=0", "frames"), glMs = of("webgl antialias=0", "allMs");
    for (const c of cases) {
      const fps = of(c.name, "frames"), ms = of(c.name, "allMs");
      console.log(`fps [${flag}] median of ${repeats}: ${c.name}: ${fps.toFixed(1)} frames/s` +
                  (c.agents ? `, ${of(c.name, "poses").toFixed(1)} poses drawn/s of ${offered[c.agents].toFixed(0)} offered` : "") +
                  `; ${(fps / glFps).toFixed(2)} of bare WebGL without multisampling (${glFps.toFixed(1)}), ${(fps / rafFps).toFixed(2)} of bare rAF (${rafFps.toFixed(1)}); ` +
                  `Chromium's CPU a frame ${ms.toFixed(1)} ms (GPU process ${of(c.name, "gpuMs").toFixed(1)}, renderer ${of(c.name, "rendererMs").toFixed(1)}) = ` +
                  `${(ms / glMs).toFixed(1)}x bare WebGL's ${glMs.toFixed(1)} ms (load ${load()})`);
    }
  }
}

async function latency() {
  const scenario = a.scenario || "deploy/scenarios/fig12_frameless_3d.yaml";
  const run = await startRun(a.sextant, [scenario, "--out", join(work, "latency"), "--domain", a.domain, "--mode", "realtime"]);
  const { page, close } = await openPage(run.url);
  await waitFor("the page drawing", () => page.evaluate(() => window.sextantView.renders.length > 20), 60000, 100);
  // The world's publish times, fetched while the run (and so its view) lasts.
  const live = { published: [] };
  const started = Date.now();
  while (Date.now() - started < Number(a.seconds || 15) * 1000) {
    try {
      const got = await (await fetch(new URL("api/live", run.url))).json();
      live.published.push(...got.published);
    } catch { break; }
    await sleep(1000);
  }
  const renders = await page.evaluate(() => window.sextantView.renders.map((r) => [String(r.logTime), r.received, r.rendered]));
  await close();
  run.process.kill("SIGINT");
  await run.exited;
  const published = new Map(live.published.map(([step, log, pub]) => [String(log), pub / 1e6]));
  const toRender = [], toReceive = [];
  for (const [log, received, rendered] of renders) {
    const p = published.get(log);
    if (p === undefined || rendered === undefined) continue;
    toRender.push(rendered - p);
    toReceive.push(received - p);
  }
  check(toRender.length > 20, `only ${toRender.length} poses matched`);
  console.log(`latency (realtime ${scenario}): world's telemetry publish -> page render: p50 ${quantile(toRender, 0.5).toFixed(1)} ms, ` +
    `p90 ${quantile(toRender, 0.9).toFixed(1)} ms, p99 ${quantile(toRender, 0.99).toFixed(1)} ms, max ${Math.max(...toRender).toFixed(1)} ms; ` +
    `-> the page's receipt p50 ${quantile(toReceive, 0.5).toFixed(1)} ms (${toRender.length} poses; load ${load()})`);
}

async function cost() {
  const scenario = a.scenario || "deploy/scenarios/fig12_frameless_3d.yaml";
  const runs = Number(a.runs || 3);
  const results = { plain: [], view: [] };
  for (let k = 0; k < runs; ++k) {
    for (const kind of ["plain", "view"]) {
      const out = join(work, `cost_${kind}_${k}`);
      if (kind === "plain") {
        sextant("run", scenario, "--out", out, "--domain", a.domain, "--quiet", "--no-plot");
      } else {
        // The view joined to the domain with a page open and drawing before the run starts, so
        // that the browser's start-up is not counted: what watching costs the run.
        const view = await startView(a.sextant, ["--domain", a.domain, "--scenario", scenario, "--run-dir", out]);
        const { page, close } = await openPage(view.url);
        await waitFor("the page", () => page.evaluate(() => window.sextantView && window.sextantView.connected && window.sextantView.frames > 0), 60000, 100);
        sextant("run", scenario, "--out", out, "--domain", a.domain, "--quiet", "--no-plot");
        const drawn = await page.evaluate(() => window.sextantView.renders.length);
        check(drawn > 0, "the page drew nothing of the run");
        await close();
        await stopView(view);
      }
      const s = JSON.parse(readFileSync(join(out, "summary.json"), "utf8"));
      results[kind].push(s.exchange_p50_us ?? s.step_wall_us);
      console.log(`cost: ${kind} run ${k}: step_wall_us ${s.step_wall_us}, exchange_p50_us ${s.exchange_p50_us} (load ${load()})`);
    }
  }
  const median = (xs) => quantile(xs, 0.5);
  const plain = median(results.plain), view = median(results.view);
  console.log(`cost (${scenario}, lockstep, ${runs} runs each, alternating): exchange p50 ${plain} us plain, ${view} us with a view and a page watching: ` +
    `${(((view - plain) / plain) * 100).toFixed(1)} % (load ${load()})`);
}

const benches = { seek, fps, latency, cost };
if (!benches[what]) { console.error(`usage: bench_view.mjs ${Object.keys(benches).join("|")} --sextant S --work DIR [--domain D]`); process.exit(2); }
await benches[what]();
process.exit(0);
