// The plots of the bearing and synchronisation errors against time (uPlot), redrawn at most
// five times a second. Log scale: the series hold log10 of the error on a linear axis labelled
// in decades (uPlot's own log distribution loops on ranges of many decades with zeros in them).
import uPlot from "./vendor/uPlot.esm.js";
import { $, view } from "./state.js";

function makePlot(el, label, color) {
  return new uPlot({
    width: 420, height: 150,
    scales: { x: { time: false }, y: { range: (u, min, max) => [Math.floor(Math.min(min, max - 1)), Math.ceil(max)] } },
    axes: [{ label: "t [s]", size: 30 },
           { size: 55, incrs: [1, 2, 5, 10], values: (u, v) => v.map((x) => (x == null ? "" : `1e${Math.round(x)}`)) }],
    series: [{}, { label, stroke: color, width: 1.5, points: { show: false } }],
    legend: { show: false },
    cursor: { show: false },
  }, [[], []], el);
}

const plots = { bearing: makePlot($("plot-bearing"), "bearing", "#c0392b"),
                sync: makePlot($("plot-sync"), "sync", "#2471a3") };
let dirty = false;
setInterval(() => {
  if (!dirty) return;
  dirty = false;
  plots.bearing.setData(view.bearing);
  plots.sync.setData(view.sync);
}, 200);

const positive = (x) => Math.log10(x > 1e-17 ? x : 1e-17);  // an exact zero at the floor

/// One /errors row at simulated time t; a row at or before the last one (a seek back) first
/// drops what lies from t on.
export function plotErrors(t, bearing, sync) {
  const push = (series, value) => {
    const xs = series[0];
    if (xs.length && t <= xs[xs.length - 1]) {
      let k = xs.length; while (k > 0 && xs[k - 1] >= t) --k;
      series[0].length = k; series[1].length = k;
    }
    series[0].push(t); series[1].push(positive(value));
  };
  push(view.bearing, bearing);
  push(view.sync, sync);
  dirty = true;
}
