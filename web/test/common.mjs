// Helpers of the view's tests (web/test/*.mjs, run by ctest: tests/CMakeLists.txt): start
// `sextant view`, read a run's CSV files, wait for conditions. Every wait is bounded.
import { spawn } from "node:child_process";
import { readFileSync } from "node:fs";

// The processes a test started, stopped when it exits however it exits (a fail() in the middle
// of a try exits without its finally): `sextant view` by SIGTERM, `sextant run` by SIGINT (it
// then stops its world and agents).
const children = new Map();
process.on("exit", () => {
  for (const [child, signal] of children) if (child.exitCode === null && child.signalCode === null) child.kill(signal);
});
function started(child, signal) {
  children.set(child, signal);
  child.on("exit", () => children.delete(child));
  return child;
}

export function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exit(1);
}

export function check(condition, message) {
  if (!condition) fail(message);
}

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

export async function waitFor(what, predicate, timeoutMs = 20000, periodMs = 25) {
  const started = Date.now();
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() - started > timeoutMs) fail(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await sleep(periodMs);
  }
}

export function args() {
  const out = {};
  const argv = process.argv.slice(2);
  for (let i = 0; i < argv.length; ++i) {
    if (!argv[i].startsWith("--")) fail(`unexpected argument ${argv[i]}`);
    out[argv[i].slice(2)] = argv[i + 1];
    ++i;
  }
  return out;
}

/// `sextant view ...` on a free port (--port 0); resolves with {process, url, port} once it
/// printed the address it serves.
export function startView(sextant, viewArgs, { env = process.env } = {}) {
  const child = started(spawn(sextant, ["view", ...viewArgs, "--port", "0"], { env, stdio: ["ignore", "pipe", "pipe"] }), "SIGTERM");
  let output = "";
  child.stderr.on("data", (d) => { output += d; process.stderr.write(d); });
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => { child.kill("SIGTERM"); reject(new Error(`sextant view did not start: ${output}`)); }, 30000);
    child.stdout.on("data", (d) => {
      output += d;
      process.stdout.write(d);
      const m = /serving (http:\/\/[^\s]+)/.exec(output);
      if (m) {
        clearTimeout(timer);
        const url = m[1].endsWith("/") ? m[1] : `${m[1]}/`;
        resolve({ process: child, url, port: Number(new URL(url).port), output: () => output });
      }
    });
    child.on("exit", (code) => { clearTimeout(timer); reject(new Error(`sextant view exited ${code}: ${output}`)); });
  });
}

export function stopView(view) {
  return new Promise((resolve) => {
    if (view.process.exitCode !== null) { resolve(view.process.exitCode); return; }
    view.process.removeAllListeners("exit");
    view.process.on("exit", (code) => resolve(code));
    view.process.kill("SIGTERM");
  });
}

/// trajectory.csv by time: [{t, poses: [{p, q}] by agent}], the numbers as JavaScript reads
/// them (the same doubles as the CSV's 17 digits).
export function readTrajectory(dir) {
  const lines = readFileSync(`${dir}/trajectory.csv`, "utf8").trim().split("\n");
  check(lines[0] === "t,agent,px,py,pz,qw,qx,qy,qz", `${dir}/trajectory.csv: header ${lines[0]}`);
  const rows = [];
  let current = null;
  for (const line of lines.slice(1)) {
    const [t, agent, px, py, pz, qw, qx, qy, qz] = line.split(",").map(Number);
    if (!current || current.t !== t) { current = { t, poses: [] }; rows.push(current); }
    current.poses[agent] = { p: [px, py, pz], q: [qw, qx, qy, qz] };
  }
  return rows;
}

export function readErrors(dir) {
  const lines = readFileSync(`${dir}/errors.csv`, "utf8").trim().split("\n");
  const header = lines[0].split(",");
  return lines.slice(1).map((line) => {
    const values = line.split(",").map(Number);
    return Object.fromEntries(header.map((h, i) => [h, values[i]]));
  });
}

export function readEvents(dir) {
  return readFileSync(`${dir}/events.jsonl`, "utf8").split("\n").filter((l) => l.length > 0);
}

export async function playback(url, request) {
  const response = await fetch(new URL("api/playback", url), request ? {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(request),
  } : {});
  if (!response.ok) fail(`/api/playback ${JSON.stringify(request)}: ${response.status} ${await response.text()}`);
  return response.json();
}

/// The pose of a foxglove.PosesInFrame entry as [p, q(w,x,y,z)].
export function pose(entry) {
  const { position: p, orientation: o } = entry;
  return { p: [p.x, p.y, p.z], q: [o.w, o.x, o.y, o.z] };
}

/// `sextant run SCENARIO --view 0 ...` (a live run with its view on a free port); resolves with
/// {process, url, exited: Promise<code>} once the view serves.
export function startRun(sextant, runArgs) {
  const child = started(spawn(sextant, ["run", ...runArgs, "--view", "0", "--no-plot"], { stdio: ["ignore", "pipe", "pipe"] }), "SIGINT");
  let output = "";
  const exited = new Promise((resolve) => child.on("exit", (code) => resolve(code)));
  child.stderr.on("data", (d) => { output += d; process.stderr.write(d); });
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => { child.kill("SIGINT"); reject(new Error(`the run's view did not start: ${output}`)); }, 60000);
    let found = false;
    child.stdout.on("data", (d) => {
      output += d;
      process.stdout.write(d);
      const m = /serving (http:\/\/[^\s]+)/.exec(output);
      if (m && !found) {
        found = true;
        clearTimeout(timer);
        resolve({ process: child, url: m[1].endsWith("/") ? m[1] : `${m[1]}/`, exited, output: () => output });
      }
    });
    exited.then((code) => { if (!found) { clearTimeout(timer); reject(new Error(`sextant run exited ${code}: ${output}`)); } });
  });
}

export function running(child) {
  return child.exitCode === null && child.signalCode === null;
}
