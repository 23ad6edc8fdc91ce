// The dashboard: the runs of one chuted, and one run watched live (its
// profiles, traces, applied commands and warnings) with its controls.
// Everything the page shows comes from the gateway's WebSocket and is
// written as text (never as HTML).
import './style.css';
import { Connection } from './connection.js';
import { wireControls } from './controls.js';
import { GapCounter } from './gaps.js';
import { formatNumber } from './numbers.js';
import { RunPlots } from './plots.js';
import { stressRatio } from './stress.js';
import { TraceSeries } from './traces.js';

const token = document.querySelector('meta[name="chute-token"]').content;
const ENDED = new Set(['FINISHED', 'STOPPED', 'FAILED']);
const $ = (id) => document.getElementById(id);

const state = {
  runs: [], run: new URLSearchParams(location.hash.slice(1)).get('run'),
  gaps: new GapCounter(), traces: new TraceSeries(), profile: null, tracesChanged: false,
  commands: [], events: [], drawScheduled: false, lastDisconnect: '',
};
// Read by the browser tests and the latency bench: every drawn live profile
// frame's delay from the gateway's receipt to the end of its drawing [ms].
window.chuteWeb = { latencies: [], drawn: [], profilesDrawn: 0, stressRatio, state };

let plots = null;


function progress(r) {
  if (r.phase === 'QUEUED') return `queued #${r.queue_position}`;
  const total = r.run_time ? ` / ${formatNumber(r.run_time)}` : '';
  return `t = ${formatNumber(r.time, 4)}${total} tau`;
}

function cell(row, text) {
  const td = document.createElement('td');
  td.textContent = text;
  row.appendChild(td);
}

function renderRuns() {
  const body = $('runs').tBodies[0];
  body.replaceChildren();
  for (const r of state.runs) {
    const row = document.createElement('tr');
    row.dataset.run = r.run_id;
    if (r.run_id === state.run) row.className = 'selected';
    cell(row, r.label ? `${r.run_id} (${r.label})` : r.run_id);
    cell(row, r.held ? `${r.phase}, held` : r.phase);
    cell(row, r.flow_state);
    cell(row, formatNumber(r.tilt_deg));
    cell(row, progress(r));
    row.addEventListener('click', () => select(r.run_id));
    body.appendChild(row);
  }
  renderRunLine();
}

function renderRunLine() {
  const r = state.runs.find((x) => x.run_id === state.run);
  if (!r) return;
  const parts = [`${r.phase}${r.held ? ' (held)' : ''}`, `flow ${r.flow_state}`, `tilt ${formatNumber(r.tilt_deg, 4)} deg`,
    `step ${r.step}`, progress(r), `N = ${r.pile_count}`];
  if (r.warning) parts.push(`warning: ${r.warning}`);
  if (r.failure_reason) parts.push(`failed: ${r.failure_reason}`);
  $('run-line').textContent = parts.join(' | ');
  const tilt = $('tilt');
  if (tilt.value === '' && document.activeElement !== tilt && r.tilt_deg !== null) tilt.value = r.tilt_deg;
}

function renderList(id, items, text) {
  const list = $(id);
  list.replaceChildren(...items.slice(-50).reverse().map((item) => {
    const li = document.createElement('li');
    li.textContent = text(item);
    return li;
  }));
}

function commandText(c) {
  const [name, args] = Object.entries(c.body.request).find(([k]) => k !== 'at_step' && k !== 'at_time') || ['?', {}];
  const shown = Object.entries(args || {}).filter(([k]) => k !== 'run_id').map(([k, v]) => `${k}=${v}`).join(' ');
  return `after step ${c.body.step}: ${name}${shown ? ` ${shown}` : ''}`;
}

function eventText(s) {
  const b = s.body;
  return `step ${s.step} (t = ${formatNumber(s.time)}): ${b.event}, ${b.flow_state}${b.reason ? `: ${b.reason}` : ''}`;
}

function renderGaps() {
  $('gaps').textContent = [state.gaps.summary(), state.lastDisconnect].filter(Boolean).join(' | ');
}

function select(run) {
  if (run === state.run && plots) return;
  state.run = run;
  state.gaps = new GapCounter();
  state.traces.clear();
  state.profile = null;
  state.commands = []; state.events = [];
  $('tilt').value = '';
  history.replaceState(null, '', `#run=${encodeURIComponent(run)}`);
  $('run-panel').hidden = false;
  $('run-title').textContent = `Run ${run}`;
  if (!plots) plots = new RunPlots($('profiles'), $('traces'), profileDrawn);
  connection.send({ type: 'watch', run });
  renderRuns();
  renderList('commands', [], commandText);
  renderList('events', [], eventText);
  renderGaps();
}

function autoSelect() {
  if (state.run) {
    if (!plots) select(state.run);
    return;
  }
  const live = state.runs.filter((r) => !ENDED.has(r.phase));
  const pick = (live.length ? live : state.runs).at(-1);
  if (pick) select(pick.run_id);
}

function scheduleDraw() {
  if (state.drawScheduled) return;
  state.drawScheduled = true;
  requestAnimationFrame(draw);
}

function draw() {
  state.drawScheduled = false;
  if (!plots) return;
  const frame = state.profile;
  if (frame) {
    state.profile = null;
    const b = frame.body;
    plots.drawProfile({ z: b.z, vx: b.vx, phi: b.phi, tx: b.tx, ratio: stressRatio(b.sxz, b.szz) }, frame);
    const tilts = b.min_tilt_deg === null ? '' : b.min_tilt_deg === b.max_tilt_deg
      ? `, tilt ${formatNumber(b.min_tilt_deg, 4)} deg` : `, tilt ${formatNumber(b.min_tilt_deg, 4)}-${formatNumber(b.max_tilt_deg, 4)} deg`;
    $('frame-line').textContent = `profile frame #${frame.seq}: steps ${b.start_step}-${b.end_step}, `
      + `t = ${formatNumber(b.start_time)}-${formatNumber(b.end_time)} tau, ${b.samples} samples${tilts}`;
  }
  if (state.tracesChanged) {
    state.tracesChanged = false;
    plots.drawTraces(state.traces.columns());
  }
}

function profileDrawn(frame) {
  window.chuteWeb.profilesDrawn += 1;
  // When each live frame was drawn, by its sequence number: the browser
  // test matches it against the frame's receipt by a subscriber of chuted's own.
  const d = window.chuteWeb.drawn;
  d.push([frame.seq, Date.now()]);
  if (d.length > 10000) d.splice(0, d.length - 10000);
  if (frame.cached) return;  // sent before the gateway listened: no receipt time to measure from
  const l = window.chuteWeb.latencies;
  l.push(Date.now() - frame.received_ms);
  if (l.length > 10000) l.splice(0, l.length - 10000);
}

function onStream(m) {
  if (m.run !== state.run || !state.gaps.take(m.kind, m.instance, m.seq)) return;
  if (m.kind === 'profile') {
    state.profile = m;
  } else if (m.kind === 'trace') {
    state.traces.add(m.time, m.step, m.body.ke, m.body.vx, m.body.tilt_deg);
    state.tracesChanged = true;
  } else if (m.kind === 'command') {
    state.commands.push(m);
    renderList('commands', state.commands, commandText);
  } else if (m.kind === 'status') {
    state.events.push(m);
    renderList('events', state.events, eventText);
  }
  renderGaps();
  scheduleDraw();
}

function onHistory(h) {
  if (h.run !== state.run) return;
  state.traces.addRows(h.traces);
  state.tracesChanged = true;
  // The history holds what this page may have seen before a reconnect: taken once.
  for (const c of h.commands) if (state.gaps.take('command', c.instance, c.seq)) state.commands.push(c);
  for (const s of h.statuses) if (state.gaps.take('status', s.instance, s.seq)) state.events.push(s);
  renderList('commands', state.commands, commandText);
  renderList('events', state.events, eventText);
  scheduleDraw();
}

function onMessage(m) {
  if (m.type === 'stream') onStream(m);
  else if (m.type === 'runs') {
    state.runs = m.runs;
    $('runs-note').textContent = m.reachable ? (m.error || (m.runs.length ? '' : 'no runs yet'))
      : `chuted is not answering: ${m.error}`;
    $('connection').textContent = m.reachable ? 'live' : 'chuted unreachable';
    $('connection').className = m.reachable ? 'badge ok' : 'badge bad';
    renderRuns();
    autoSelect();
  } else if (m.type === 'history') onHistory(m);
  else if (m.type === 'error') $('reply').textContent = `gateway: ${m.reason}`;
}

function onState(what, downSince) {
  const badge = $('connection');
  if (what === 'connected') {
    badge.textContent = 'connected'; badge.className = 'badge ok';
    if (downSince) {
      const seconds = ((Date.now() - downSince) / 1000).toFixed(1);
      state.lastDisconnect = `gateway lost at ${new Date(downSince).toLocaleTimeString()}, back after ${seconds} s`;
      renderGaps();
    }
  } else {
    badge.textContent = what === 'disconnected' ? 'gateway lost: reconnecting' : 'connecting';
    badge.className = 'badge bad';
  }
}

const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
const connection = new Connection(`${scheme}://${location.host}/ws?token=${encodeURIComponent(token)}`, {
  onOpen: () => { if (state.run && plots) connection.send({ type: 'watch', run: state.run }); },
  onMessage, onState,
});

wireControls({
  token, currentRun: () => state.run,
  show: (text, kind) => { const r = $('reply'); r.textContent = text; r.className = `reply ${kind}`; },
});
