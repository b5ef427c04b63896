// The numbers of `sextant view` (docs/performance.md, "View"); each with its baseline in the
// same run. Usage (from the build tree; DDS ones under the machine's DDS lock):
//   node web/test/bench_view.mjs seek    --sextant build/coordinator/sextant --work /tmp/vb
//   node web/test/bench_view.mjs fps     --sextant ... --work ...
//   node web/test/bench_view.mjs latency --sextant ... --work ... --domain 93
//   node web/test/bench_view.mjs cost    --sextant ... --work ... --domain 93 [--runs 3]
import { chromium } from "playwright-core";
import { execFileSync } from "node:child_process";
import { mkdirSync, mkdtempSync, readFileSync, rmSync, statSync } from "node:fs";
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
function recordedRun(name, agents, duration, dimension = 3) {
  const dir = join(work, name);
  sextant("generate", "henneberg", "--agents", String(agents), "--dimension", String(dimension), "--seed", "3",
          "--out", join(work, `${name}.formation.yaml`), "--scenario", join(work, `${name}.yaml`),
          "--duration", String(duration));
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

async function fps() {
  for (const [name, agents, query] of [["fps_8", 8, ""], ["fps_256", 256, ""],
                                       ["fps_256", 256, "?antialias=0"]]) {
    const dir = recordedRun(name, agents, Number(a.duration || 20));
    const view = await startView(a.sextant, [dir, "--play"]);
    const { page, close } = await openPage(view.url, query);
    await waitFor("the page drawing", () => page.evaluate((n) => window.sextantView.agents === n && window.sextantView.frames > 10, agents), 60000, 100);
    const f0 = await page.evaluate(() => [window.sextantView.frames, window.sextantView.renders.length, performance.now()]);
    await sleep(10000);
    const f1 = await page.evaluate(() => [window.sextantView.frames, window.sextantView.renders.length, performance.now()]);
    const seconds = (f1[2] - f0[2]) / 1000;
    await close();
    await stopView(view);
    console.log(`fps ${name}${query}: ${agents} agents, ${((f1[0] - f0[0]) / seconds).toFixed(1)} frames/s, ` +
      `${((f1[1] - f0[1]) / seconds).toFixed(1)} poses/s received, over ${seconds.toFixed(1)} s (load ${load()})`);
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
        await waitFor("the page", () => page.evaluate(() => window.sextantView && window.sextantView.connected && window.sextantView.frames > 5), 60000, 100);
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
