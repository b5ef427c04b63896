// Headless Chromium (Debian's /usr/bin/chromium, WebGL through SwiftShader) loads the page of
// `sextant view` as a person would and checks what it shows:
//   - the formation is drawn: at the screen position of every agent the pixel has the agents'
//     colour, and the canvas is not one colour (not blank);
//   - the page's own readout (step, agents) equals the run's;
//   - replay (--replay DIR): a seek moves the drawn agents to the positions recorded at that
//     time (trajectory.csv), and the pixels follow;
//   - live (--live URL): the readout moves while the run runs.
// Screenshots go to --screenshots DIR (docs/figures when made for the docs).
import { chromium } from "playwright-core";
import { mkdirSync, mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { args, check, fail, readTrajectory, running, sleep, startRun, startView, stopView, waitFor } from "./common.mjs";

const a = args();
export const chromiumArgs = ["--headless=new", "--no-sandbox", "--use-angle=swiftshader",
  "--enable-unsafe-swiftshader", "--disable-gpu-sandbox", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--no-first-run"];

async function openBrowser() {
  const profile = mkdtempSync(join(tmpdir(), "sextant-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: a.chromium || "/usr/bin/chromium", headless: true, args: chromiumArgs,
    viewport: { width: 1280, height: 720 }, ignoreDefaultArgs: ["--headless"],
  });
  return { context, close: async () => { await context.close(); rmSync(profile, { recursive: true, force: true }); } };
}

/// In the page: the canvas pixels at every agent's projected centre and a histogram summary.
async function pixels(page) {
  return page.evaluate(() => window.sextantView.pixelCheck());
}

function checkDrawn(where, px, agents) {
  check(px.agents.length === agents, `${where}: ${px.agents.length} agents projected, the run has ${agents}`);
  const onAgent = px.agents.filter((p) => p.agentColour).length;
  // An agent hidden behind another is fine; most must be seen.
  check(onAgent >= Math.ceil(0.75 * agents), `${where}: the agents' colour at ${onAgent} of ${agents} agent positions ` +
        `(${JSON.stringify(px.agents.slice(0, 4))})`);
  check(px.distinctColours > 20, `${where}: the canvas has ${px.distinctColours} colours (blank?)`);
  check(px.backgroundShare < 0.995 && px.backgroundShare > 0.3, `${where}: background covers ${px.backgroundShare} of the canvas`);
}

async function replay() {
  const dir = a.replay;
  const trajectory = readTrajectory(dir);
  const view = await startView(a.sextant, [dir]);
  const browser = await openBrowser();
  try {
    const page = await browser.context.newPage();
    const logs = [];
    page.on("console", (m) => logs.push(m.text()));
    page.on("pageerror", (e) => fail(`page error: ${e.message} ${e.stack}`));
    await page.goto(view.url);
    const n = trajectory[0].poses.length;
    await waitFor("the page to draw the formation", () => page.evaluate((n) =>
      window.sextantView && window.sextantView.agents === n && window.sextantView.formation &&
      window.sextantView.renders.length > 0 &&
      window.sextantView.renders[window.sextantView.renders.length - 1].rendered !== undefined, n), 30000, 100);
    await sleep(300);
    check(await page.textContent("#agents") === String(n), `the page says ${await page.textContent("#agents")} agents, the run has ${n}`);
    check(await page.textContent("#step") === "0", `the page says step ${await page.textContent("#step")} at the start`);
    checkDrawn("replay at t = 0", await pixels(page), n);
    if (a.screenshots) await page.screenshot({ path: join(a.screenshots, "view_replay_start.png") });
    // Seek to a recorded time in the middle and then to the end: the agents move there.
    for (const row of [trajectory[trajectory.length >> 1], trajectory[trajectory.length - 1]]) {
      await page.evaluate((t) => window.sextantPlayback({ op: "seek", t }), row.t);
      await waitFor(`the page at t = ${row.t}`, () => page.evaluate((t) => window.sextantView.t === t, row.t), 10000);
      await sleep(200);
      const shown = await page.evaluate(() => window.sextantView.poses);
      shown.forEach((s, i) => {
        for (let k = 0; k < 3; ++k) {
          check(s.p[k] === row.poses[i].p[k], `after the seek to t = ${row.t}: agent ${i} drawn at p[${k}] = ${s.p[k]}, recorded ${row.poses[i].p[k]}`);
        }
      });
      checkDrawn(`replay at t = ${row.t}`, await pixels(page), n);
      const step = Number(await page.textContent("#step"));
      const summaryStep = await page.evaluate(() => window.sextantView.step);
      check(step === summaryStep && step > 0, `the page's step ${step} after the seek`);
    }
    const steps = JSON.parse(readFileSync(`${dir}/summary.json`, "utf8")).steps;
    check(Number(await page.textContent("#step")) === steps, `the page says step ${await page.textContent("#step")} at the end, summary.json ${steps}`);
    if (a.screenshots) await page.screenshot({ path: join(a.screenshots, "view_replay_end.png") });
    console.log(`page (replay): ${n} agents drawn at t = 0, after seeks to the middle and the end; step ${steps}`);
  } finally {
    await browser.close();
    await stopView(view);
  }
}

async function live() {
  // --live SCENARIO --run-dir DIR --domain D: the page of `sextant run SCENARIO --view 0`.
  // The browser first: on a loaded machine its start would otherwise eat the run's seconds.
  const browser = await openBrowser();
  let run = null;
  try {
    const page = await browser.context.newPage();
    page.on("pageerror", (e) => fail(`page error: ${e.message} ${e.stack}`));
    run = await startRun(a.sextant, [a.live, "--out", a["run-dir"], "--domain", a.domain]);
    await page.goto(run.url);
    await waitFor("the page to draw the live formation", () => page.evaluate(() =>
      window.sextantView && window.sextantView.agents > 0 && window.sextantView.renders.length > 0 &&
      window.sextantView.renders[window.sextantView.renders.length - 1].rendered !== undefined &&
      window.sextantView.step !== null && window.sextantView.formation), 60000, 50);
    const n = await page.evaluate(() => window.sextantView.formation.agents);
    check(await page.textContent("#agents") === String(n), `the page says ${await page.textContent("#agents")} agents, the run has ${n}`);
    const first = Number(await page.textContent("#step"));
    await waitFor("the live step to move", async () => Number(await page.textContent("#step")) > first || !running(run.process), 30000, 20);
    check(running(run.process), "the run ended before the page's step moved");
    checkDrawn("live", await pixels(page), n);
    if (a.screenshots) await page.screenshot({ path: join(a.screenshots, "view_live.png") });
    const code = await run.exited;
    // 0 converged, 1 not converged within the scenario's time (a realtime run on a loaded
    // machine may fall short of the tolerance): both are runs the view watched to their end.
    check(code === 0 || code === 1, `sextant run --view exited ${code}`);
    const steps = JSON.parse(readFileSync(`${a["run-dir"]}/summary.json`, "utf8")).steps;
    await waitFor("the page at the run's last step", async () => Number(await page.textContent("#step")) === steps, 10000);
    console.log(`page (live): ${n} agents drawn, step ${first} -> ${steps} (the run's last)`);
  } finally {
    await browser.close();
    if (run && running(run.process)) run.process.kill("SIGINT");
  }
}

if (a.screenshots) mkdirSync(a.screenshots, { recursive: true });
if (a.replay) await replay();
else if (a.live) await live();
else fail("give --replay DIR or --live SCENARIO --run-dir DIR --domain D");
console.log("page_test: 1 passed, 0 failed");
process.exit(0);
