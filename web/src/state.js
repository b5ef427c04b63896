// What the page shows now, shared by its modules and readable by tests and scripts
// (window.sextantView; docs/view.md).
export const view = {
  connected: false,
  mode: "-",           // live | replay
  scenario: "",
  step: null,
  t: null,
  agents: 0,
  frames: 0,           // frames rendered (on demand: a new pose, the camera moved, a resize)
  poses: [],           // [{p: [x, y, z], q: [w, x, y, z]}], world frame, by agent id
  formation: null,     // the run: {scenario, mode, law, dimension, agents, edges, target p*}
  ghost: null,         // the target formation where /formation places it, per agent
  edgeErrors: [],      // per edge, max of both ends of |g_ij - g*_ij| (the law's frame)
  bearing: [[], []],   // t, log10 error
  sync: [[], []],
  events: [],
  statuses: [],        // /status by agent
  faults: new Map(),   // active scripted faults (fault_start .. fault_end of /events)
  renders: [],         // per /agents message drawn: {logTime, received, rendered} (wall ms)
  playback: null,
};
window.sextantView = view;

export const $ = (id) => document.getElementById(id);
