#!/usr/bin/env node
// The independent reader of Sextant's run.mcap in the tests (docs/recording.md): the MCAP
// project's own reader (@mcap/core, zstd from @mcap/support), Foxglove's published JSON
// schemas (@foxglove/schemas, validated with ajv), and Foxglove's OMG IDL parser and CDR
// reader (@foxglove/omgidl-parser, -serialization) for the /dds channels. Nothing here shares
// code with the C++ writer.
//
//   check_run.js check DIR [--dds] [--idl-dir D]  the file against DIR's CSV and JSON outputs
//   check_run.js equal RUN_DIR SIM_DIR             a lockstep run's file against sim's
//   check_run.js truncated DIR                     a file cut short (a world killed mid-run)
//   check_run.js sizes DIR                         bytes per channel, compressed and not
//   check_run.js layout LAYOUT DIR                 the Foxglove layout against DIR/run.mcap
//
// Prints one JSON object of facts on stdout; on a failed check, the reasons on stderr and
// exit 1 (exit 2: the npm packages are missing or the command line is wrong).
"use strict";

const fs = require("fs");
const path = require("path");

function need(name) {
  try {
    return require(name);
  } catch (error) {
    process.stderr.write(
      `check_run.js: the npm package ${name} is missing (${error.message.split("\n")[0]}).\n` +
        "Install the tests' reader with `npm ci --prefix tests/mcap` (deploy/install-deps.sh does).\n");
    process.exit(2);
  }
}
const { McapIndexedReader, McapStreamReader } = need("@mcap/core");
const { loadDecompressHandlers } = need("@mcap/support");
const foxgloveSchemas = need("@foxglove/schemas/jsonschema");
const Ajv = need("ajv");
const { crc32 } = need("@foxglove/crc");
const { parseIDL } = need("@foxglove/omgidl-parser");
const { MessageReader } = need("@foxglove/omgidl-serialization");

const failures = [];
function expect(condition, message) {
  if (!condition) failures.push(message);
  return condition;
}
function finish(facts) {
  process.stdout.write(JSON.stringify(facts) + "\n");
  if (failures.length > 0) {
    const shown = failures.slice(0, 40);
    process.stderr.write(`${failures.length} check(s) failed:\n  ${shown.join("\n  ")}\n`);
    process.exit(1);
  }
}

const decoder = new TextDecoder();
const text = (bytes) => decoder.decode(bytes);

/// A readable over a buffer that counts the bytes read (to see that a seek reads little).
function bufferReadable(buffer) {
  const readable = {
    bytesRead: 0,
    size: async () => BigInt(buffer.length),
    read: async (offset, size) => {
      readable.bytesRead += Number(size);
      if (offset + size > BigInt(buffer.length)) throw new Error("read past the end");
      return new Uint8Array(buffer.buffer, buffer.byteOffset + Number(offset), Number(size));
    },
  };
  return readable;
}

async function openIndexed(file) {
  const buffer = fs.readFileSync(file);
  const readable = bufferReadable(buffer);
  const reader = await McapIndexedReader.Initialize({
    readable,
    decompressHandlers: await loadDecompressHandlers(),
  });
  return { buffer, readable, reader };
}

/// Every message of the file in log-time order, through the chunk and message indexes.
async function indexedMessages(reader, args = {}) {
  const messages = [];
  for await (const m of reader.readMessages({ validateCrcs: true, ...args })) messages.push(m);
  return messages;
}

/// Every record from the start, linearly (validating every chunk CRC).
async function streamRecords(buffer) {
  const stream = new McapStreamReader({
    validateCrcs: true,
    decompressHandlers: await loadDecompressHandlers(),
  });
  stream.append(new Uint8Array(buffer.buffer, buffer.byteOffset, buffer.length));
  const records = [];
  let error;
  try {
    for (let r; (r = stream.nextRecord()); ) records.push(r);
  } catch (e) {
    error = e;
  }
  return { records, done: stream.done(), error, stream };
}

function readCsv(file) {
  const lines = fs.readFileSync(file, "utf8").split("\n").filter((l) => l.length > 0);
  const header = lines[0].split(",");
  return { header, rows: lines.slice(1).map((l) => l.split(",")) };
}

/// trajectory.csv as rows of n agents: [{t, agents: [[px,py,pz,qw,qx,qy,qz] as strings]}].
function trajectoryRows(dir) {
  const { header, rows } = readCsv(path.join(dir, "trajectory.csv"));
  expect(header.join(",") === "t,agent,px,py,pz,qw,qx,qy,qz", "trajectory.csv header");
  const out = [];
  for (const row of rows) {
    if (row[1] === "0") out.push({ t: row[0], agents: [] });
    out[out.length - 1].agents.push(row.slice(2));
  }
  return out;
}

/// The CSV's number: 17 significant digits that read back to the double (JS reads them
/// correctly rounded, as strtod does).
const csvNumber = (s) => Number(s);
const same = (a, b) => Object.is(a, b);
const logTimeOf = (t) => BigInt(Math.round(t * 1e9));

function checkTime(timestamp, logTime, what) {
  expect(timestamp && BigInt(timestamp.sec) * 1000000000n + BigInt(timestamp.nsec) === logTime,
         `${what}: timestamp ${JSON.stringify(timestamp)} is not its log time ${logTime}`);
}

function byTopic(reader, messages) {
  const out = {};
  for (const [, channel] of reader.channelsById) out[channel.topic] = [];
  for (const m of messages) out[reader.channelsById.get(m.channelId).topic].push(m);
  return out;
}

function ajvFor() {
  return new Ajv({ strict: false, allErrors: false });
}

// ------------------------------------------------------------------------------------------
// check DIR

async function check(dir, options) {
  const file = path.join(dir, "run.mcap");
  const { buffer, readable, reader } = await openIndexed(file);
  const facts = { file: file, bytes: buffer.length };

  // Structure: magic at both ends, a summary with statistics and chunk indexes.
  const magic = Buffer.from([0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]);
  expect(buffer.subarray(0, 8).equals(magic), "no MCAP magic at the start");
  expect(buffer.subarray(buffer.length - 8).equals(magic), "no MCAP magic at the end");
  expect(reader.statistics !== undefined, "no Statistics record in the summary");
  expect(reader.chunkIndexes.length > 0, "no Chunk Index records");
  facts.chunks = reader.chunkIndexes.length;
  for (const chunk of reader.chunkIndexes) {
    expect(chunk.compression === "zstd", `chunk at ${chunk.chunkStartOffset}: compression ${chunk.compression}`);
    expect(chunk.messageIndexOffsets.size > 0, `chunk at ${chunk.chunkStartOffset}: no message indexes`);
  }
  // The data section's CRC (the readers do not check it: this does).
  expect(reader.dataSectionCrc !== undefined && reader.dataSectionCrc !== 0, "no data section CRC");
  if (reader.dataSectionCrc) {
    const computed = crc32(buffer.subarray(0, Number(reader.dataEndOffset)));
    expect(computed === reader.dataSectionCrc,
           `data section CRC ${computed} differs from the DataEnd record's ${reader.dataSectionCrc}`);
  }

  // Every message through the indexes, and again by a linear read: the same messages.
  const messages = await indexedMessages(reader);
  const stream = await streamRecords(buffer);
  expect(!stream.error, `linear read failed: ${stream.error}`);
  expect(stream.done, "the linear read did not reach the end of the file");
  const linear = stream.records.filter((r) => r.type === "Message");
  expect(linear.length === messages.length,
         `${messages.length} messages through the indexes, ${linear.length} read linearly`);
  const key = (m) => `${m.channelId}/${m.sequence}/${m.logTime}/${m.publishTime}/${m.data.length}`;
  const keys = new Set(linear.map(key));
  expect(messages.every((m) => keys.has(key(m))), "a message read through the indexes is not in the file");
  for (let k = 1; k < messages.length; ++k) {
    if (messages[k].logTime < messages[k - 1].logTime) {
      expect(false, "the indexed reader's messages are not in log-time order");
      break;
    }
  }
  // Statistics against the messages.
  const counts = {};
  for (const [id, channel] of reader.channelsById) {
    const n = messages.filter((m) => m.channelId === id).length;
    counts[channel.topic] = n;
    expect(BigInt(n) === reader.statistics.channelMessageCounts.get(id),
           `${channel.topic}: ${n} messages, statistics say ${reader.statistics.channelMessageCounts.get(id)}`);
  }
  expect(BigInt(messages.length) === reader.statistics.messageCount, "statistics message_count");
  facts.counts = counts;
  const topics = byTopic(reader, messages);

  // The run's metadata and outputs.
  const metadata = {};
  for await (const m of reader.readMetadata()) metadata[m.name] = Object.fromEntries(m.metadata);
  expect(metadata["sextant.run"], "no sextant.run metadata");
  expect(metadata["sextant.summary"], "no sextant.summary metadata");
  const run = metadata["sextant.run"] || {};
  const summary = JSON.parse(fs.readFileSync(path.join(dir, "summary.json"), "utf8"));
  if (metadata["sextant.summary"]) {
    expect(JSON.stringify(JSON.parse(metadata["sextant.summary"].json)) === JSON.stringify(summary),
           "sextant.summary differs from summary.json");
  }
  const n = Number(run.agents);
  const edges = JSON.parse(run.edges || "[]");
  expect(n === summary.agents, `sextant.run agents ${run.agents}, summary.json ${summary.agents}`);
  expect(run.mode === summary.mode, `sextant.run mode ${run.mode}, summary.json ${summary.mode}`);
  const dt = Number(run.dt);
  const recordEvery = Number(run.record_every);

  // The channels: topics, encodings, schemas.
  const wanted = {
    "/formation": ["foxglove.SceneUpdate", "jsonschema", "json"],
    "/agents": ["foxglove.PosesInFrame", "jsonschema", "json"],
    "/errors": ["sextant.Errors", "jsonschema", "json"],
    "/events": ["foxglove.Log", "jsonschema", "json"],
    "/status": ["sextant.AgentStatus", "jsonschema", "json"],
  };
  if (options.dds) {
    wanted["/dds/sensing"] = ["sextant::msg::Sensing", "omgidl", "cdr"];
    wanted["/dds/command"] = ["sextant::msg::Command", "omgidl", "cdr"];
  }
  const channels = {};
  for (const [, channel] of reader.channelsById) channels[channel.topic] = channel;
  expect(Object.keys(channels).sort().join() === Object.keys(wanted).sort().join(),
         `channels ${Object.keys(channels).sort()} (wanted ${Object.keys(wanted).sort()})`);
  const validators = {};
  for (const [topic, [schemaName, schemaEncoding, messageEncoding]] of Object.entries(wanted)) {
    const channel = channels[topic];
    if (!expect(channel, `no channel ${topic}`)) continue;
    const schema = reader.schemasById.get(channel.schemaId);
    expect(schema && schema.name === schemaName, `${topic}: schema ${schema && schema.name}`);
    expect(schema && schema.encoding === schemaEncoding, `${topic}: schema encoding ${schema && schema.encoding}`);
    expect(channel.messageEncoding === messageEncoding, `${topic}: message encoding ${channel.messageEncoding}`);
    if (schemaEncoding === "jsonschema" && schema) {
      const own = ajvFor().compile(JSON.parse(text(schema.data)));
      const published = schemaName.startsWith("foxglove.")
        ? ajvFor().compile(foxgloveSchemas[schemaName.slice("foxglove.".length)])
        : undefined;
      validators[topic] = { own, published };
    }
  }

  // Every JSON message: valid JSON, valid against the file's schema and Foxglove's.
  const parsed = {};
  for (const [topic, v] of Object.entries(validators)) {
    parsed[topic] = [];
    let bad = 0;
    for (const m of topics[topic] || []) {
      let value;
      try {
        value = JSON.parse(text(m.data));
      } catch (e) {
        expect(false, `${topic}: a message is not JSON: ${e.message}`);
        break;
      }
      parsed[topic].push(value);
      if (bad < 3 && !v.own(value)) {
        ++bad;
        expect(false, `${topic} at ${m.logTime}: not valid against its own schema: ${JSON.stringify(v.own.errors)}`);
      }
      if (v.published && bad < 3 && !v.published(value)) {
        ++bad;
        expect(false, `${topic} at ${m.logTime}: not valid against @foxglove/schemas: ${JSON.stringify(v.published.errors)}`);
      }
    }
  }

  // /agents against trajectory.csv, bit for bit; log times = t in ns.
  const trajectory = trajectoryRows(dir);
  const agents = parsed["/agents"] || [];
  expect(agents.length === trajectory.length,
         `/agents has ${agents.length} messages, trajectory.csv ${trajectory.length} rows of ${n} agents`);
  let mismatches = 0;
  for (let k = 0; k < Math.min(agents.length, trajectory.length); ++k) {
    const row = trajectory[k];
    const msg = agents[k];
    const logTime = topics["/agents"][k].logTime;
    const t = csvNumber(row.t);
    if (logTime !== logTimeOf(t)) {
      expect(false, `/agents ${k}: log time ${logTime}, trajectory.csv t ${row.t}`);
      break;
    }
    checkTime(msg.timestamp, logTime, `/agents ${k}`);
    expect(msg.frame_id === "world", `/agents ${k}: frame ${msg.frame_id}`);
    if (!expect(msg.poses.length === row.agents.length && row.agents.length === n,
                `/agents ${k}: ${msg.poses.length} poses, ${row.agents.length} CSV rows`)) break;
    for (let i = 0; i < n; ++i) {
      const [px, py, pz, qw, qx, qy, qz] = row.agents[i].map(csvNumber);
      const p = msg.poses[i];
      const ok = same(p.position.x, px) && same(p.position.y, py) && same(p.position.z, pz) &&
                 same(p.orientation.w, qw) && same(p.orientation.x, qx) &&
                 same(p.orientation.y, qy) && same(p.orientation.z, qz);
      if (!ok && mismatches++ < 5) {
        expect(false, `/agents at t ${row.t}, agent ${i}: ${JSON.stringify(p)} against ${row.agents[i]}`);
      }
    }
  }
  facts.rows = agents.length;

  // /errors against errors.csv, bit for bit; drifts against summary.json.
  const errorsCsv = readCsv(path.join(dir, "errors.csv"));
  const errors = parsed["/errors"] || [];
  expect(errors.length === errorsCsv.rows.length, `/errors ${errors.length} messages, errors.csv ${errorsCsv.rows.length} rows`);
  for (let k = 0; k < Math.min(errors.length, errorsCsv.rows.length); ++k) {
    const [t, bearing, sync] = errorsCsv.rows[k].map(csvNumber);
    const e = errors[k];
    if (!(same(e.t, t) && same(e.bearing_error, bearing) && same(e.sync_error, sync))) {
      expect(false, `/errors ${k}: ${JSON.stringify(e)} against errors.csv ${errorsCsv.rows[k]}`);
      break;
    }
    expect(e.step === Math.round(t / dt), `/errors ${k}: step ${e.step} at t ${t}`);
    checkTime(e.timestamp, topics["/errors"][k].logTime, `/errors ${k}`);
    expect(topics["/errors"][k].logTime === logTimeOf(t), `/errors ${k}: log time`);
  }
  if (errors.length > 0) {
    const last = errors[errors.length - 1];
    expect(same(last.centroid_drift, summary.centroid_drift),
           `last /errors centroid_drift ${last.centroid_drift}, summary.json ${summary.centroid_drift}`);
    expect(same(last.scale_drift, summary.scale_drift),
           `last /errors scale_drift ${last.scale_drift}, summary.json ${summary.scale_drift}`);
    const smallest = Math.min(...errors.map((e) => e.min_distance));
    expect(smallest >= summary.min_distance, "/errors min_distance below the run's minimum");
    if (recordEvery === 1) {
      expect(same(smallest, summary.min_distance),
             `min of /errors min_distance ${smallest}, summary.json ${summary.min_distance}`);
    }
    // The drifts, recomputed from trajectory.csv (an independent computation: round-off apart).
    const centroid = (row) => [0, 1, 2].map((c) => row.agents.reduce((s, a) => s + csvNumber(a[c]), 0) / n);
    const c0 = centroid(trajectory[0]);
    for (const k of [Math.floor(errors.length / 2), errors.length - 1]) {
      const c = centroid(trajectory[k]);
      const drift = Math.hypot(c[0] - c0[0], c[1] - c0[1], c[2] - c0[2]);
      expect(Math.abs(drift - errors[k].centroid_drift) <= 1e-12 * (1 + Math.hypot(...c0)),
             `/errors ${k}: centroid_drift ${errors[k].centroid_drift}, from the CSV ${drift}`);
    }
  }

  // /formation: the agents' spheres and axes at their poses, the edges, the ghost.
  const formation = parsed["/formation"] || [];
  expect(formation.length === agents.length, `/formation ${formation.length} messages, /agents ${agents.length}`);
  const frameless = run.law === "frameless";
  for (let k = 0; k < Math.min(formation.length, agents.length); ++k) {
    const f = formation[k];
    const ids = f.entities.map((e) => e.id).join(",");
    if (!expect(ids === "agents,edges,target", `/formation ${k}: entities ${ids}`)) break;
    const [agentsEntity, edgesEntity, target] = f.entities;
    for (const e of f.entities) {
      expect(e.frame_id === "world", `/formation ${k}: entity ${e.id} in frame ${e.frame_id}`);
      checkTime(e.timestamp, topics["/formation"][k].logTime, `/formation ${k} ${e.id}`);
    }
    const poses = agents[k].poses;
    const spheresOk = agentsEntity.spheres.length === n &&
      agentsEntity.spheres.every((s, i) => JSON.stringify(s.pose) === JSON.stringify(poses[i]));
    const axesOk = agentsEntity.lines.length === (frameless ? n : 0) &&
      agentsEntity.lines.every((l, i) => JSON.stringify(l.pose) === JSON.stringify(poses[i]) && l.type === 2);
    const line = edgesEntity.lines[0];
    const edgesOk = edgesEntity.lines.length === 1 && line.type === 2 &&
      line.points.length === n &&
      line.points.every((p, i) => JSON.stringify(p) === JSON.stringify(poses[i].position)) &&
      JSON.stringify(line.indices) === JSON.stringify(edges.flat());
    const ghost = target.lines[0];
    const ghostOk = target.lines.length === 1 && ghost.points.length === n &&
      JSON.stringify(ghost.indices) === JSON.stringify(edges.flat()) && ghost.color.a < 1;
    if (!(spheresOk && axesOk && edgesOk && ghostOk)) {
      expect(false, `/formation ${k}: spheres ${spheresOk}, axes ${axesOk}, edges ${edgesOk}, target ${ghostOk}`);
      break;
    }
  }
  // The ghost at the end of a converged run: the formation itself, to within the tolerance.
  if (summary.converged && formation.length > 0) {
    const line = formation[formation.length - 1].entities[2].lines[0];
    const { position: c, orientation: q } = line.pose;
    const ghost = line.points.map((p) => {
      const r = rotate([q.w, q.x, q.y, q.z], [p.x, p.y, p.z]);
      return { x: c.x + r[0], y: c.y + r[1], z: c.z + r[2] };
    });
    const poses = agents[agents.length - 1].poses;
    const mean = ["x", "y", "z"].map((c) => poses.reduce((s, p) => s + p.position[c], 0) / n);
    const scale = Math.sqrt(poses.reduce((s, p) => s + (p.position.x - mean[0]) ** 2 +
                                          (p.position.y - mean[1]) ** 2 + (p.position.z - mean[2]) ** 2, 0) / n);
    let far = 0;
    for (let i = 0; i < n; ++i) {
      far = Math.max(far, Math.hypot(ghost[i].x - poses[i].position.x, ghost[i].y - poses[i].position.y,
                                     ghost[i].z - poses[i].position.z));
    }
    facts.ghost_distance = far;
    expect(far < 0.05 * scale, `the ghost is ${far} from the converged formation`);
  }

  // /events: the lines of events.jsonl, as written, in order.
  const lines = fs.readFileSync(path.join(dir, "events.jsonl"), "utf8").split("\n").filter((l) => l);
  const events = parsed["/events"] || [];
  expect(events.length === lines.length, `/events ${events.length} messages, events.jsonl ${lines.length} lines`);
  for (let k = 0; k < Math.min(events.length, lines.length); ++k) {
    const line = JSON.parse(lines[k]);
    const e = events[k];
    if (!expect(e.message === lines[k] && e.name === line.event, `/events ${k}: ${e.message} against ${lines[k]}`)) break;
    expect(topics["/events"][k].logTime === logTimeOf(line.t), `/events ${k}: log time ${topics["/events"][k].logTime}, t ${line.t}`);
    expect([2, 3, 4].includes(e.level), `/events ${k}: level ${e.level}`);
  }

  // /status: every agent ready at the start, then a message per change the events make.
  const status = parsed["/status"] || [];
  const initial = status.slice(0, n);
  expect(initial.length === n && initial.every((s, i) => s.agent === i && s.t === 0),
         "/status does not start with every agent at t = 0");
  const expected = expectedStatus(lines.map((l) => JSON.parse(l)), n);
  const got = status.map((s) => `${s.agent}:${s.state}@${s.t}`);
  expect(JSON.stringify(got.slice(0, expected.length)) === JSON.stringify(expected) &&
           got.length === expected.length,
         `/status ${JSON.stringify(got.slice(0, 12))}..., expected ${JSON.stringify(expected.slice(0, 12))}...`);
  facts.status = got.length;

  // Seek by time through the indexes: the row in the middle alone, reading little of the file.
  if (agents.length > 2) {
    const middle = topics["/agents"][Math.floor(agents.length / 2)];
    const before = readable.bytesRead;
    const seek = await indexedMessages(reader, { topics: ["/agents"], startTime: middle.logTime, endTime: middle.logTime });
    const read = readable.bytesRead - before;
    expect(seek.length === 1 && Buffer.from(seek[0].data).equals(Buffer.from(middle.data)),
           `seeking /agents to ${middle.logTime}: ${seek.length} messages`);
    facts.seek_bytes = read;
    if (reader.chunkIndexes.length >= 4) {
      expect(read < buffer.length / 2, `seeking one row read ${read} of ${buffer.length} bytes`);
    }
    const after = await indexedMessages(reader, { startTime: middle.logTime });
    expect(after.length > 0 && after.every((m) => m.logTime >= middle.logTime), "messages before the seek time");
  }

  if (options.dds) checkDds(reader, topics, channels, trajectory, run, { ...options, summary }, facts);
  finish(facts);
}

/// The /status sequence the events imply (a separate derivation of the writer's rules).
function expectedStatus(events, n) {
  const state = Array(n).fill("ready");
  const before = Array(n).fill("ready");
  const out = [];
  for (let i = 0; i < n; ++i) out.push(`${i}:ready@0`);
  const live = (s) => s === "ready" || s === "back";
  for (const e of events) {
    const i = e.agent;
    if (!(Number.isInteger(i) && i >= 0 && i < n)) continue;
    let next;
    if (e.event === "agent_killed") next = "lost";
    else if (e.event === "agent_restarted") next = "back";
    else if (e.event === "agent_lost" && (live(state[i]) || state[i] === "frozen")) next = "lost";
    else if (e.event === "agent_back" && !live(state[i])) next = "back";
    else if (e.event === "fault_start" && e.kind === "freeze") { before[i] = state[i]; next = "frozen"; }
    else if (e.event === "fault_end" && e.kind === "freeze" && state[i] === "frozen") next = before[i];
    else if (e.event === "deadline_missed" || e.event === "commands_late") next = state[i];  // counts
    if (next === undefined) continue;
    if (next === state[i] && e.event !== "deadline_missed" && e.event !== "commands_late") continue;
    state[i] = next;
    out.push(`${i}:${next}@${e.t}`);
  }
  return out;
}

function checkDds(reader, topics, channels, trajectory, run, options, facts) {
  const n = Number(run.agents);
  const dt = Number(run.dt);
  const recordEvery = Number(run.record_every);
  const d = Number(run.dimension);
  const readers = {};
  for (const [topic, idl, root] of [["/dds/sensing", "sensing", "sextant::msg::Sensing"],
                                    ["/dds/command", "command", "sextant::msg::Command"]]) {
    const schema = reader.schemasById.get(channels[topic].schemaId);
    const data = text(schema.data);
    if (options.idlDir) {
      expect(data === fs.readFileSync(path.join(options.idlDir, idl + ".idl"), "utf8"),
             `${topic}: the schema is not the text of idl/${idl}.idl`);
    }
    readers[topic] = new MessageReader(root, parseIDL(data));
  }
  const rowAt = new Map(trajectory.map((r) => [logTimeOf(csvNumber(r.t)), r]));
  const runIds = new Set();
  const perStep = new Map();
  let far = 0;
  let decoded = 0;
  for (const m of topics["/dds/sensing"]) {
    const s = readers["/dds/sensing"].readMessage(m.data);
    ++decoded;
    runIds.add(String(s.run));
    const step = Number(s.step);
    expect(s.agent >= 0 && s.agent < n, `/dds/sensing: agent ${s.agent}`);
    expect(step % recordEvery === 0, `/dds/sensing: step ${step} is not a recorded step`);
    expect(same(s.t, step * dt), `/dds/sensing: t ${s.t} at step ${step}`);
    expect(m.logTime === logTimeOf(s.t), `/dds/sensing: log time ${m.logTime}, t ${s.t}`);
    expect(s.dimension === d, `/dds/sensing: dimension ${s.dimension}`);
    perStep.set(step, (perStep.get(step) || 0) + 1);
    // The bearings sensed against the CSV's poses of that step: g_ij in B_i = Q_i^T e_ij / |e_ij|.
    const row = rowAt.get(m.logTime);
    if (row && s.stage === 0 && d === 3) {
      const pose = (i) => row.agents[i].map(csvNumber);
      const [px, py, pz, qw, qx, qy, qz] = pose(s.agent);
      for (const nb of s.neighbours) {
        const [jx, jy, jz] = pose(nb.neighbour);
        const e = [jx - px, jy - py, jz - pz];
        const norm = Math.hypot(...e);
        const g = rotateInverse([qw, qx, qy, qz], e.map((x) => x / norm));
        far = Math.max(far, Math.hypot(g[0] - nb.g_B[0], g[1] - nb.g_B[1], g[2] - nb.g_B[2]));
      }
    }
  }
  expect(runIds.size === 1, `/dds/sensing: run ids ${[...runIds]}`);
  // Without faults every agent is sent every round (scripted kills and drops keep some away).
  const faults = options.summary && options.summary.faults !== undefined;
  for (const [step, count] of perStep) {
    if (!faults) expect(count >= n, `/dds/sensing: ${count} samples at step ${step}, fewer than ${n} agents`);
  }
  if (!faults && run.mode === "lockstep") {
    expect(perStep.size === Math.floor((Number(run.steps) - 1) / recordEvery) + 1,
           `/dds/sensing: samples of ${perStep.size} steps`);
  }
  facts.sensing = topics["/dds/sensing"].length;
  facts.sensing_steps = perStep.size;
  facts.sensing_bearing_error = far;
  if (options.noiseless) expect(far < 1e-9, `/dds/sensing bearings ${far} from the CSV's poses`);
  const commandsPerStep = new Map();
  for (const m of topics["/dds/command"]) {
    const c = readers["/dds/command"].readMessage(m.data);
    ++decoded;
    const step = Number(c.step);
    expect(runIds.has(String(c.run)), `/dds/command: run ${c.run}`);
    expect(c.agent >= 0 && c.agent < n, `/dds/command: agent ${c.agent}`);
    expect(c.v_B.length === d, `/dds/command: v_B of ${c.v_B.length}`);
    expect(step % recordEvery === 0, `/dds/command: step ${step} not recorded`);
    expect(m.logTime === logTimeOf(step * dt), `/dds/command: log time ${m.logTime} at step ${step}`);
    commandsPerStep.set(step, (commandsPerStep.get(step) || 0) + 1);
  }
  facts.commands = topics["/dds/command"].length;
  facts.decoded = decoded;
  if (run.mode === "lockstep" && !faults) {
    for (const step of perStep.keys()) {
      expect((commandsPerStep.get(step) || 0) >= n, `/dds/command: ${commandsPerStep.get(step)} answers to step ${step}`);
    }
  }
  // Publish times: the wall clock (after 2020), not the log time.
  const wall = topics["/dds/sensing"].every((m) => m.publishTime > 1577836800000000000n);
  expect(wall, "/dds/sensing publish times are not the wall clock");
}

/// R(q) v for a unit quaternion (w, x, y, z).
function rotate([w, x, y, z], v) {
  return rotateInverse([w, -x, -y, -z], v);
}

/// R(q)^T v for a unit quaternion (w, x, y, z).
function rotateInverse([w, x, y, z], v) {
  const R = [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
  return [0, 1, 2].map((c) => R[0][c] * v[0] + R[1][c] * v[1] + R[2][c] * v[2]);
}

// ------------------------------------------------------------------------------------------
// equal RUN_DIR SIM_DIR

async function equal(runDir, simDir) {
  const a = await openIndexed(path.join(runDir, "run.mcap"));
  const b = await openIndexed(path.join(simDir, "run.mcap"));
  const ra = byTopic(a.reader, await indexedMessages(a.reader));
  const rb = byTopic(b.reader, await indexedMessages(b.reader));
  const facts = { compared: {} };
  for (const topic of Object.keys(rb)) {
    if (!expect(ra[topic], `the run has no ${topic}, sim has`)) continue;
    let x = ra[topic];
    let y = rb[topic];
    if (topic === "/events") {
      // The simulation's events (faults, divergence) are the run's; each process's own
      // bookkeeping is not (sim: start, end; run: all_matched, command_totals, ...).
      const simulation = (m) => !["start", "end"].includes(JSON.parse(JSON.parse(text(m.data)).message).event);
      const kinds = new Set(y.filter(simulation).map((m) => JSON.parse(text(m.data)).name));
      y = y.filter(simulation);
      x = x.filter((m) => kinds.has(JSON.parse(text(m.data)).name));
    }
    facts.compared[topic] = y.length;
    if (!expect(x.length === y.length, `${topic}: ${x.length} messages in the run, ${y.length} in sim`)) continue;
    for (let k = 0; k < y.length; ++k) {
      if (x[k].logTime !== y[k].logTime || !Buffer.from(x[k].data).equals(Buffer.from(y[k].data))) {
        expect(false, `${topic} ${k} differs: ${text(x[k].data).slice(0, 200)} / ${text(y[k].data).slice(0, 200)}`);
        break;
      }
    }
    // Publish times: the wall clock in the run, the log time in sim.
    expect(y.every((m) => m.publishTime === m.logTime), `${topic}: sim's publish times are not its log times`);
    expect(x.every((m) => m.publishTime > 1577836800000000000n), `${topic}: the run's publish times are not the wall clock`);
  }
  finish(facts);
}

// ------------------------------------------------------------------------------------------
// truncated DIR: a file cut short keeps its complete chunks.

async function truncated(dir) {
  const file = path.join(dir, "run.mcap");
  const buffer = fs.readFileSync(file);
  const facts = { bytes: buffer.length };
  let indexed = true;
  try {
    await McapIndexedReader.Initialize({ readable: bufferReadable(buffer), decompressHandlers: await loadDecompressHandlers() });
  } catch (e) {
    indexed = false;
  }
  expect(!indexed, "the file is complete: it was not cut short");
  const { records, done, error, stream } = await streamRecords(buffer);
  expect(!error, `the linear read failed: ${error}`);
  expect(!done, "the linear read says the file is whole");
  const channels = new Map();
  for (const r of records) if (r.type === "Channel") channels.set(r.id, r.topic);
  const agents = records.filter((r) => r.type === "Message" && channels.get(r.channelId) === "/agents");
  const chunks = records.filter((r) => r.type === "MessageIndex").length;
  facts.messages = records.filter((r) => r.type === "Message").length;
  facts.rows = agents.length;
  facts.message_indexes = chunks;
  // What the reader could not read: the unfinished tail (at most the chunk being written).
  facts.tail_bytes = stream.bytesRemaining();
  const trajectory = trajectoryRows(dir);
  facts.csv_rows = trajectory.length;
  expect(agents.length > 0, "no /agents message recovered");
  for (let k = 0; k < agents.length; ++k) {
    const msg = JSON.parse(text(agents[k].data));
    const row = trajectory[k];
    if (!expect(row, `/agents ${k} is beyond trajectory.csv`)) break;
    const ok = msg.poses.every((p, i) => {
      const [px, py, pz, qw, qx, qy, qz] = row.agents[i].map(csvNumber);
      return same(p.position.x, px) && same(p.position.y, py) && same(p.position.z, pz) &&
        same(p.orientation.w, qw) && same(p.orientation.x, qx) && same(p.orientation.y, qy) && same(p.orientation.z, qz);
    });
    if (!expect(ok && agents[k].logTime === logTimeOf(csvNumber(row.t)), `/agents ${k} differs from trajectory.csv row ${k}`)) break;
  }
  facts.lost_rows = trajectory.length - agents.length;
  // At most the chunk being filled is lost: 4 MiB of records (the writer's bound), i.e. that
  // many bytes of rows (a row: its /formation, /agents and /errors messages).
  const rowTopics = new Set(["/formation", "/agents", "/errors"]);
  const rowBytes = records.filter((r) => r.type === "Message" && rowTopics.has(channels.get(r.channelId)))
    .reduce((sum, r) => sum + r.data.length + 31, 0) / Math.max(1, agents.length);
  facts.row_bytes = Math.round(rowBytes);
  expect(facts.lost_rows * rowBytes <= 4 * 1024 * 1024 + rowBytes,
         `${facts.lost_rows} rows lost, more than one chunk of ${Math.round(rowBytes)}-byte rows`);
  finish(facts);
}

// ------------------------------------------------------------------------------------------
// sizes DIR

async function sizes(dir) {
  const { buffer, reader } = await openIndexed(path.join(dir, "run.mcap"));
  const messages = await indexedMessages(reader);
  const facts = { bytes: buffer.length, uncompressed: {}, chunks: reader.chunkIndexes.length };
  for (const m of messages) {
    const topic = reader.channelsById.get(m.channelId).topic;
    facts.uncompressed[topic] = (facts.uncompressed[topic] || 0) + m.data.length;
  }
  for (const name of ["trajectory.csv", "errors.csv", "events.jsonl"]) {
    const f = path.join(dir, name);
    if (fs.existsSync(f)) facts[name] = fs.statSync(f).size;
  }
  finish(facts);
}

// ------------------------------------------------------------------------------------------
// layout LAYOUT DIR: what can be checked of a Foxglove layout without Foxglove: its panels are
// of Foxglove's types, its tree names exactly its panels, and every topic and message path it
// shows exists in a run's file with a schema that panel renders (the numbers a plot reads are
// numbers in every message).

const PANEL_SCHEMAS = {
  "3D": ["foxglove.SceneUpdate", "foxglove.PosesInFrame"],
  RosOut: ["foxglove.Log"],
  Plot: null,  // any JSON message with the numeric field
};

async function layout(file, dir) {
  const config = JSON.parse(fs.readFileSync(file, "utf8"));
  const { reader } = await openIndexed(path.join(dir, "run.mcap"));
  const channels = {};
  for (const [, channel] of reader.channelsById) channels[channel.topic] = channel;
  const schemaOf = (topic) => reader.schemasById.get(channels[topic].schemaId).name;
  const messages = byTopic(reader, await indexedMessages(reader));
  const facts = { panels: Object.keys(config.configById), paths: [] };
  const inTree = [];
  const walk = (node) => {
    if (typeof node === "string") inTree.push(node);
    else if (node && typeof node === "object") {
      expect(["row", "column"].includes(node.direction), `layout: direction ${node.direction}`);
      walk(node.first);
      walk(node.second);
    }
  };
  walk(config.layout);
  expect(JSON.stringify(inTree.sort()) === JSON.stringify(Object.keys(config.configById).sort()),
         `layout tree ${inTree} against panels ${Object.keys(config.configById)}`);
  const kinds = {};
  for (const [id, panel] of Object.entries(config.configById)) {
    const kind = id.split("!")[0];
    kinds[kind] = (kinds[kind] || 0) + 1;
    if (!expect(kind in PANEL_SCHEMAS, `layout: panel ${id} of an unknown type`)) continue;
    if (kind === "3D") {
      expect(panel.followTf === "world", `layout: ${id} follows ${panel.followTf}`);
      for (const topic of Object.keys(panel.topics)) {
        if (!expect(channels[topic], `layout: ${id} shows ${topic}, which the file has not`)) continue;
        expect(PANEL_SCHEMAS["3D"].includes(schemaOf(topic)), `layout: ${id}: ${topic} is ${schemaOf(topic)}`);
      }
      expect(panel.topics["/formation"] && panel.topics["/formation"].visible, `layout: ${id} hides /formation`);
    } else if (kind === "RosOut") {
      const topic = panel.topicToRender;
      expect(channels[topic] && PANEL_SCHEMAS.RosOut.includes(schemaOf(topic)), `layout: ${id} reads ${topic}`);
    } else if (kind === "Plot") {
      for (const p of panel.paths) {
        const [, topic, field] = /^(\/[^.]+)\.(\w+)$/.exec(p.value) || [];
        facts.paths.push(p.value);
        if (!expect(topic && channels[topic], `layout: ${id} plots ${p.value}: no such topic`)) continue;
        const values = messages[topic].map((m) => JSON.parse(text(m.data))[field]);
        expect(values.length > 0 && values.every((v) => typeof v === "number"),
               `layout: ${id} plots ${p.value}: not a number in every message`);
        expect(p.timestampMethod === "receiveTime", `layout: ${p.value} not on the log time`);
      }
    }
  }
  expect(kinds["3D"] === 1 && kinds.Plot === 2 && kinds.RosOut === 1,
         `layout: panels ${JSON.stringify(kinds)} (a 3-D panel, two plots, a log)`);
  finish(facts);
}

async function main() {
  const [command, ...args] = process.argv.slice(2);
  const flag = (name) => args.includes(name);
  const value = (name) => (args.includes(name) ? args[args.indexOf(name) + 1] : undefined);
  const positional = args.filter((a, k) => !a.startsWith("--") && !(k > 0 && args[k - 1] === "--idl-dir"));
  if (command === "check" && positional.length === 1) {
    await check(positional[0], { dds: flag("--dds"), idlDir: value("--idl-dir"), noiseless: flag("--noiseless") });
  } else if (command === "equal" && positional.length === 2) {
    await equal(positional[0], positional[1]);
  } else if (command === "truncated" && positional.length === 1) {
    await truncated(positional[0]);
  } else if (command === "layout" && positional.length === 2) {
    await layout(positional[0], positional[1]);
  } else if (command === "sizes" && positional.length === 1) {
    await sizes(positional[0]);
  } else {
    process.stderr.write("usage: check_run.js check DIR [--dds] [--idl-dir D] [--noiseless] | equal RUN SIM | truncated DIR | sizes DIR | layout LAYOUT DIR\n");
    process.exit(2);
  }
}

main().catch((e) => {
  process.stderr.write(`check_run.js: ${e.stack || e}\n`);
  process.exit(1);
});
