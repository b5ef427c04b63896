// A replay's controls: play/pause, speed and the seek bar, through /api/playback (the
// replay's clock, never the run). window.sextantPlayback(request) for tests and scripts.
import { $, view } from "./state.js";

export async function playback(request) {
  const response = await fetch("/api/playback", request ? {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(request),
  } : {});
  if (!response.ok) throw new Error(await response.text());
  view.playback = await response.json();
  showPlayback();
  return view.playback;
}
window.sextantPlayback = playback;

let seeking = false;
function showPlayback() {
  const p = view.playback;
  if (!p) return;
  $("play").textContent = p.playing ? "pause" : "play";
  if (!seeking) {
    const span = p.end - p.start;
    $("seek").value = span > 0 ? Math.round(((p.t - p.start) / span) * 1000) : 0;
  }
  $("seek-time").textContent = `${p.t.toFixed(2)} / ${p.end.toFixed(2)} s`;
}

$("play").onclick = () => playback({ op: view.playback && view.playback.playing ? "pause" : "play" });
$("speed").onchange = () => playback({ op: "speed", speed: Number($("speed").value) });
$("seek").oninput = () => { seeking = true; };
$("seek").onchange = () => {
  seeking = false;
  const p = view.playback;
  if (!p) return;
  playback({ op: "seek", t: p.start + (Number($("seek").value) / 1000) * (p.end - p.start) });
};
setInterval(() => { if (view.mode === "replay") playback().catch(() => {}); }, 500);
