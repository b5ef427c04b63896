// The page's text: the header's readouts (step, simulated time, real-time factor, agents), the
// table of agents (state, late/missing, active faults) and the event log.
import { $, view } from "./state.js";

export function readout() {
  $("step").textContent = view.step ?? "-";
  $("time").textContent = view.t === null ? "-" : view.t.toFixed(3);
  $("agents").textContent = view.agents;
  $("mode").textContent = view.mode;
  $("scenario").textContent = view.scenario;
}

// Real-time factor: simulated seconds per wall second over the last two seconds, as the page
// receives them.
const rtfWindow = [];
export function notePoseTime(t) {
  rtfWindow.push({ wall: performance.now(), t });
  while (rtfWindow.length > 2 && rtfWindow[rtfWindow.length - 1].wall - rtfWindow[0].wall > 2000) {
    rtfWindow.shift();
  }
}
setInterval(() => {
  if (rtfWindow.length >= 2) {
    const a = rtfWindow[0], b = rtfWindow[rtfWindow.length - 1];
    const wall = (b.wall - a.wall) / 1000;
    $("rtf").textContent = wall > 0.2 ? ((b.t - a.t) / wall).toFixed(2) : "-";
  }
  if (rtfWindow.length && performance.now() - rtfWindow[rtfWindow.length - 1].wall > 2000) {
    $("rtf").textContent = "0";
  }
}, 500);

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

// The table at most four times a second (a run's start sends every agent's status at once).
let statusSoon = false;
export function statusChanged() { statusSoon = true; }
setInterval(() => { if (statusSoon) { statusSoon = false; renderStatus(); } }, 250);

export function renderEvents() {
  const body = $("events").tBodies[0];
  const last = view.events.slice(-300).reverse();
  body.innerHTML = last.map((e) =>
    `<tr class="${e.level >= 4 ? "bad" : e.level === 3 ? "warn" : ""}"><td>${e.t.toFixed(2)}</td>` +
    `<td>${e.name}</td><td>${e.message.replace(/&/g, "&amp;").replace(/</g, "&lt;")}</td></tr>`).join("");
}
