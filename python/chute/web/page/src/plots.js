// The run's plots (uPlot): four depth profiles with z upwards, and three
// traces against time. Each plot follows its box's size, so the page reads
// at 1280 x 800 and on a phone alike.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { tickLabels } from './numbers.js';

const COLOURS = ['#1f6fb2', '#c2571a', '#2b8a3e', '#7b3fa0', '#b8860b', '#444'];

function sized(box, make) {
  const size = () => ({ width: Math.max(160, box.clientWidth), height: Math.max(140, box.clientHeight - 30) });
  const plot = make(size());
  new ResizeObserver(() => plot.setSize(size())).observe(box);
  return plot;
}

function box(parent, id) {
  const div = document.createElement('div');
  div.className = 'plot';
  div.id = id;
  parent.appendChild(div);
  return div;
}

// A depth profile: z on the vertical axis (uPlot's x scale turned upright).
function profilePlot(parent, id, label, colour, onDraw) {
  const b = box(parent, id);
  return sized(b, ({ width, height }) => new uPlot({
    title: label, width, height, legend: { show: false }, hooks: { draw: [() => onDraw()] },
    scales: { x: { time: false, ori: 1, dir: 1 }, y: { ori: 0 } },
    axes: [{ side: 3, label: 'z [d]', size: 40, labelSize: 16, values: tickLabels },
      { side: 2, size: 36, space: 55, values: tickLabels }],
    series: [{}, { stroke: colour, width: 2, points: { show: true, size: 4 }, spanGaps: false }],
  }, [[], []], b));
}

function tracePlot(parent, id, label, colour) {
  const b = box(parent, id);
  return sized(b, ({ width, height }) => new uPlot({
    title: label, width, height, legend: { show: false },
    scales: { x: { time: false } },
    axes: [{ label: 't [tau]', size: 36, labelSize: 16, values: tickLabels }, { size: 60, values: tickLabels }],
    series: [{}, { stroke: colour, width: 1.5, spanGaps: false }],
  }, [[], []], b));
}

export const PROFILES = [
  ['vx', 'v_x [sqrt(gd)]'], ['phi', 'phi'], ['tx', 'T_x [gd]'], ['ratio', '-sigma_xz / sigma_zz'],
];
export const TRACES = [['ke', 'KE per particle [mgd]'], ['vx', 'mean v_x [sqrt(gd)]'], ['tilt', 'tilt [deg]']];

export class RunPlots {
  // onProfileDrawn: called once a frame given to drawProfile is on the
  // canvases (uPlot draws in a microtask after setData; the last plot's
  // draw hook comes last).
  constructor(profileBox, traceBox, onProfileDrawn) {
    this.pendingDrawn = null;
    const last = PROFILES.at(-1)[0];
    const drawn = (key) => () => {
      if (key !== last || !this.pendingDrawn) return;
      const done = this.pendingDrawn;
      this.pendingDrawn = null;
      done();
    };
    this.profiles = Object.fromEntries(PROFILES.map(([key, label], i) =>
      [key, profilePlot(profileBox, `profile-${key}`, label, COLOURS[i], drawn(key))]));
    this.onProfileDrawn = onProfileDrawn;
    this.traces = Object.fromEntries(TRACES.map(([key, label], i) =>
      [key, tracePlot(traceBox, `trace-${key}`, label, COLOURS[i + 3])]));
  }

  // columns: {z: [...], vx: [...], phi: [...], tx: [...], ratio: [...]}
  drawProfile(columns, frame) {
    this.pendingDrawn = () => this.onProfileDrawn(frame);
    for (const [key] of PROFILES) this.profiles[key].setData([columns.z, columns[key]]);
  }

  // columns: {t: [...], ke: [...], vx: [...], tilt: [...]}
  drawTraces(columns) {
    for (const [key] of TRACES) this.traces[key].setData([columns.t, columns[key]]);
  }
}
