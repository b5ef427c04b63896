// The page of `sextant view` (docs/view.md): a Foxglove WebSocket client of the server that
// serves it, drawing the channels of a run:
//   /formation  foxglove.SceneUpdate  the graph and the target formation p*
//   /agents     foxglove.PosesInFrame the true poses, frame `world`
//   /errors     bearing and synchronisation errors     /status  the agents' table
//   /events     foxglove.Log          the event log
// Read-only: it subscribes and draws; a replay's play, pause, seek and speed go to
// /api/playback (the replay's clock, never the run). The modules, one idea each:
//   state.js       what the page shows (window.sextantView)
//   channels.js    the channels' messages as the page reads them
//   connection.js  the protocol: subscriptions, messages into state and scene
//   scene.js       the 3-D view (three.js), drawn on demand; bearings.js its geometry
//   plots.js       the error plots (uPlot)      panels.js  readouts, agents' table, event log
//   playback.js    a replay's controls
import "./state.js";
import "./scene.js";
import "./plots.js";
import "./panels.js";
import "./playback.js";
import { connect } from "./connection.js";

connect();
