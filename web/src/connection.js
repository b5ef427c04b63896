// The page as a Foxglove WebSocket client (foxglove.websocket.v1) of the server that serves
// it: serverInfo gives the run, advertise its channels; the page subscribes to those it draws
// and turns their messages into view (state.js) and the scene. Read-only: it only subscribes.
import { $, view } from "./state.js";
import { decodeRun, decodeFormation, decodePoses, decodeErrors, decodeStatus, decodeLog } from "./channels.js";
import { onFrame, requestRender, sceneChanged, useDimension } from "./scene.js";
import { plotErrors } from "./plots.js";
import { notePoseTime, readout, renderEvents, statusChanged } from "./panels.js";

function useRun(run) {
  view.formation = run;
  view.mode = run.source;
  view.scenario = run.scenario;
  useDimension(run.dimension);
  sceneChanged(true);  // rebuild: edges and sizes changed
  readout();
}

const handlers = {
  "/formation": (data) => {
    const f = decodeFormation(data);
    view.ghost = f.ghost;
    const rebuild = !!(view.formation && !view.formation.edges.length && f.edges.length);
    if (rebuild) view.formation.edges = f.edges;
    sceneChanged(rebuild);
  },
  "/agents": (data, logTime, received) => {
    const poses = decodePoses(data);
    view.poses = poses;
    view.t = Number(logTime) / 1e9;
    if (poses.length !== view.agents) { view.agents = poses.length; statusChanged(); }
    notePoseTime(view.t);
    view.renders.push({ logTime, received });
    pendingRender.push(view.renders.length - 1);
    sceneChanged();
    readout();
  },
  "/errors": (data, logTime) => {
    const e = decodeErrors(data);
    if (e.step !== undefined) view.step = e.step;
    plotErrors(Number(logTime) / 1e9, e.bearing, e.sync);
    readout();
  },
  "/status": (data) => {
    const s = decodeStatus(data);
    view.statuses[s.agent] = s;
    statusChanged();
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
    statusChanged();
    renderEvents();
  },
};

// /agents and /formation are parsed at the next frame, the newest only: poses may come faster
// than frames, and a 256-agent SceneUpdate is hundreds of kB (at most five a second).
const pendingRender = [];  // indices into view.renders of poses not yet drawn
let pendingAgents = null, pendingFormation = null, formationParsed = -Infinity, formationTimer = null;
const text = new TextDecoder();
const payload = (data) => JSON.parse(text.decode(new Uint8Array(data, 13)));

onFrame(() => {
  if (pendingAgents) {
    const { data, logTime, received } = pendingAgents;
    pendingAgents = null;
    handlers["/agents"](payload(data), logTime, received);
  }
  if (pendingFormation) {
    const wait = formationParsed + 200 - performance.now();
    if (wait <= 0) {
      const { data, logTime } = pendingFormation;
      pendingFormation = null;
      formationParsed = performance.now();
      handlers["/formation"](payload(data), logTime);
    } else if (!formationTimer) {
      formationTimer = setTimeout(() => { formationTimer = null; requestRender(); }, wait);
    }
  }
}, (now) => {
  if (!pendingRender.length) return;
  for (const k of pendingRender) view.renders[k].rendered = now;
  pendingRender.length = 0;
  if (view.renders.length > 20000) view.renders.splice(0, 10000);
});

export function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
  ws.binaryType = "arraybuffer";
  const bySubscription = new Map();
  let nextSubscription = 1;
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
      pendingAgents = { data: event.data, logTime, received: performance.timeOrigin + performance.now() };
      requestRender();
    } else if (topic === "/formation") {
      pendingFormation = { data: event.data, logTime };
      requestRender();
    } else {
      handlers[topic](payload(event.data), logTime);
    }
  };
}
