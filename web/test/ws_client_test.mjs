// The Foxglove project's own client (@foxglove/ws-protocol, pinned in web/package-lock.json)
// against `sextant view`: it subscribes to every advertised channel and checks
//   --replay DIR: the messages of the replayed run equal its CSV files (trajectory.csv,
//                 errors.csv) bit for bit and its events.jsonl line for line;
//   --live URL:   a live run's messages arrive while it runs (its poses equal the run's CSV
//                 at their step once it ended: --run DIR).
// Also: the server refuses client publishing with a status, and a client sending garbage is
// disconnected while the others go on.
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";
import net from "node:net";
import { args, check, fail, playback, pose, readErrors, readEvents, readTrajectory, running, sleep,
         startRun, startView, stopView, waitFor } from "./common.mjs";

const { FoxgloveClient } = wsProtocol;
const a = args();
const decoder = new TextDecoder();

function connect(url) {
  const ws = new WebSocket(url.replace(/^http/, "ws"), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const state = { channels: new Map(), byTopic: {}, serverInfo: null, statuses: [], closed: false, time: null };
  const subscriptions = new Map();
  client.on("serverInfo", (info) => { state.serverInfo = info; });
  client.on("status", (s) => state.statuses.push(s));
  client.on("close", () => { state.closed = true; });
  client.on("error", (e) => { state.error = e; });
  client.on("time", (t) => { state.time = t.timestamp; });
  client.on("advertise", (channels) => {
    for (const c of channels) {
      state.channels.set(c.id, c);
      state.byTopic[c.topic] = [];
      subscriptions.set(client.subscribe(c.id), c);
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const c = subscriptions.get(subscriptionId);
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    const message = c.encoding === "json" ? JSON.parse(decoder.decode(bytes)) : bytes;
    state.byTopic[c.topic].push({ logTime: timestamp, message, received: Date.now() });
  });
  return { client, ws, state };
}

function comparePoses(where, poses, row) {
  check(poses.length === row.poses.length, `${where}: ${poses.length} poses, the CSV has ${row.poses.length}`);
  poses.forEach((entry, i) => {
    const { p, q } = pose(entry);
    for (let k = 0; k < 3; ++k) {
      if (p[k] !== row.poses[i].p[k]) fail(`${where}: agent ${i} p[${k}] = ${p[k]}, the CSV has ${row.poses[i].p[k]}`);
    }
    for (let k = 0; k < 4; ++k) {
      if (q[k] !== row.poses[i].q[k]) fail(`${where}: agent ${i} q[${k}] = ${q[k]}, the CSV has ${row.poses[i].q[k]}`);
    }
  });
}

async function garbageIsDisconnected(url) {
  // A client that speaks no protocol is disconnected; the others stay connected.
  const bad = new WebSocket(url.replace(/^http/, "ws"), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  let closed = false, said = "";
  bad.on("message", (d, binary) => { if (!binary) said += d.toString(); });
  bad.on("close", () => { closed = true; });
  await waitFor("the garbage client to open", () => bad.readyState === WebSocket.OPEN);
  bad.send("{this is not json");
  await waitFor("the garbage client to be disconnected", () => closed, 10000);
  check(/not JSON/.test(said), `the server said ${said} to a client sending garbage`);
  // Bytes that are not HTTP at all: the connection is closed, the server still serves.
  const socket = net.connect(Number(new URL(url).port), "127.0.0.1");
  let socketClosed = false;
  socket.on("close", () => { socketClosed = true; });
  socket.on("error", () => {});
  socket.write(Buffer.from([0x00, 0xff, 0x13, 0x37, 0x0d, 0x0a, 0x0d, 0x0a]));
  await waitFor("the non-HTTP connection to be closed", () => socketClosed, 10000);
  const page = await fetch(url);
  check(page.ok && /sextant view/.test(await page.text()), "the page is not served after a garbage connection");
}

async function refusesPublishing(connection) {
  const before = connection.state.statuses.length;
  connection.client.advertise({ topic: "/steer", encoding: "json", schemaName: "x" });
  await waitFor("the server to refuse client publishing",
                () => connection.state.statuses.slice(before).some((s) => /read-only/.test(s.message)));
  check(!connection.state.closed, "the server closed a client that asked to publish (it should refuse and go on)");
}

async function replay() {
  const dir = a.replay;
  const view = await startView(a.sextant, [dir]);
  try {
    const c = connect(view.url);
    await waitFor("advertised channels", () => c.state.channels.size > 0);
    check(c.state.serverInfo.metadata.source === "replay", `serverInfo.metadata: ${JSON.stringify(c.state.serverInfo.metadata)}`);
    await refusesPublishing(c);
    await garbageIsDisconnected(view.url);
    check(!c.state.closed, "a good client was disconnected when another one sent garbage");
    const trajectory = readTrajectory(dir);
    // The state at the start came on subscribing; play the rest as fast as it goes.
    await waitFor("the state at the start", () => (c.state.byTopic["/agents"] || []).length >= 1);
    await playback(view.url, { op: "play", speed: 1e6 });
    await waitFor(`all ${trajectory.length} recorded poses`, async () =>
      c.state.byTopic["/agents"].length >= trajectory.length && (await playback(view.url)).at_end, 60000, 100);
    await sleep(200);
    const agents = c.state.byTopic["/agents"];
    check(agents.length === trajectory.length, `/agents: ${agents.length} messages, trajectory.csv has ${trajectory.length} times`);
    agents.forEach((m, k) => {
      check(m.logTime === BigInt(Math.round(trajectory[k].t * 1e9)),
            `/agents message ${k}: log time ${m.logTime} ns, trajectory.csv t = ${trajectory[k].t}`);
      comparePoses(`/agents message ${k} (t = ${trajectory[k].t})`, m.message.poses, trajectory[k]);
    });
    const errors = readErrors(dir);
    const got = c.state.byTopic["/errors"];
    check(got.length === errors.length, `/errors: ${got.length} messages, errors.csv has ${errors.length} rows`);
    got.forEach((m, k) => {
      for (const field of ["bearing_error", "sync_error"]) {
        if (m.message[field] !== errors[k][field]) fail(`/errors message ${k}: ${field} ${m.message[field]}, errors.csv ${errors[k][field]}`);
      }
    });
    const events = readEvents(dir);
    const logs = c.state.byTopic["/events"];
    check(logs.length === events.length, `/events: ${logs.length} messages, events.jsonl has ${events.length} lines`);
    logs.forEach((m, k) => check(m.message.message === events[k], `/events message ${k}: ${m.message.message} vs ${events[k]}`));
    for (const [topic, messages] of Object.entries(c.state.byTopic)) {
      check(messages.length > 0, `channel ${topic} advertised but no message of it arrived`);
    }
    // A seek back: the state at t arrives at once.
    const mid = trajectory[trajectory.length >> 1];
    const before = agents.length;
    await playback(view.url, { op: "seek", t: mid.t });
    await waitFor("the state after a seek", () => c.state.byTopic["/agents"].length > before);
    const after = c.state.byTopic["/agents"][before];
    comparePoses(`/agents after seeking to t = ${mid.t}`, after.message.poses, mid);
    console.log(`replay: ${agents.length} poses, ${got.length} errors, ${logs.length} events equal the run's files; ` +
                `channels ${Object.keys(c.state.byTopic).join(" ")}`);
    c.client.close();
  } finally {
    const code = await stopView(view);
    check(code === 0, `sextant view exited ${code} on SIGTERM`);
  }
}

async function live() {
  // --live SCENARIO: `sextant run SCENARIO --view 0 --out --run-dir --domain --domain`; its
  // messages must arrive while it runs, and equal its trajectory.csv once it ended.
  const extra = a.secure ? ["--secure"] : [];
  const run = await startRun(a.sextant, [a.live, "--out", a["run-dir"], "--domain", a.domain, ...extra]);
  const c = connect(run.url);
  await waitFor("advertised channels", () => c.state.channels.size > 0, 30000);
  check(c.state.serverInfo.metadata.source === "live", `serverInfo.metadata: ${JSON.stringify(c.state.serverInfo.metadata)}`);
  await waitFor("three live poses", () => (c.state.byTopic["/agents"] || []).length >= 3 || !running(run.process), 60000);
  check(running(run.process), `the run ended before three of its poses arrived (${(c.state.byTopic["/agents"] || []).length})`);
  const whileRunning = c.state.byTopic["/agents"].length;
  if (a.secure) {
    // A view without the run's credentials joins the domain and sees nothing of the run.
    const plain = await startView(a.sextant, ["--domain", a.domain]);
    const p = connect(plain.url);
    const seen = c.state.byTopic["/agents"].length;
    await waitFor("ten more poses in the secure view", () => c.state.byTopic["/agents"].length >= seen + 10 || !running(run.process), 60000);
    check(running(run.process), "the secure run ended before the plain view could be tried");
    check(p.state.channels.size === 0 && !(p.state.byTopic["/agents"] || []).length,
          `a view without credentials saw the secure run: ${JSON.stringify([...p.state.channels.values()].map((ch) => ch.topic))}`);
    p.client.close();
    await stopView(plain);
    console.log("live --secure: a view without the run's credentials saw no channel and no pose");
  }
  await refusesPublishing(c);
  const code = await run.exited;
  check(code === 0, `sextant run --view exited ${code}`);
  const got = c.state.byTopic["/agents"];
  // In time order; the world may send its last step twice (once more as finished).
  for (let k = 1; k < got.length; ++k) check(got[k].logTime >= got[k - 1].logTime, `live poses not in time order at ${k}: ${got[k - 1].logTime} then ${got[k].logTime}`);
  const trajectory = new Map(readTrajectory(a["run-dir"]).map((row) => [BigInt(Math.round(row.t * 1e9)), row]));
  for (const m of got) {
    const row = trajectory.get(m.logTime);
    check(row !== undefined, `a live pose at ${m.logTime} ns that trajectory.csv does not have`);
    comparePoses(`live /agents at ${m.logTime} ns`, m.message.poses, row);
  }
  const errors = c.state.byTopic["/errors"];
  check(errors.length === got.length, `${errors.length} live /errors for ${got.length} /agents`);
  check((c.state.byTopic["/events"] || []).length > 0, "no live /events (the run's events.jsonl)");
  check((c.state.byTopic["/status"] || []).length > 0, "no live /status");
  console.log(`live: ${whileRunning} poses arrived while the run ran, ${got.length} in all, each equal to trajectory.csv; ` +
              `${c.state.byTopic["/events"].length} events`);
  c.client.close();
}

if (a.replay) await replay();
else if (a.live) await live();
else fail("give --replay DIR or --live SCENARIO --run-dir DIR --domain D");
console.log("ws_client_test: 1 passed, 0 failed");
process.exit(0);
