// The session view: state, step/steps, ETA, progress, the prompt with Confirm, Abort, and the
// convergence plot — the live estimate's sigma per parameter against step, with the plan's
// [stop_early] targets as dashed lines. Fed by the session's event stream (sse.js).

import { api } from './api.js';
import { $, el, seconds } from './dom.js';
import { follow } from './sse.js';

export const PARAMETERS = [
  ['bias', 0, 'bias.x'], ['bias', 1, 'bias.y'], ['bias', 2, 'bias.z'],
  ['scale_error', 0, 'scale_error.x'], ['scale_error', 1, 'scale_error.y'], ['scale_error', 2, 'scale_error.z'],
  ['nonorthogonality', 'xy', 'nonorthogonality.xy'], ['nonorthogonality', 'xz', 'nonorthogonality.xz'],
  ['nonorthogonality', 'yz', 'nonorthogonality.yz'],
];
const TRIADS = ['accelerometer', 'gyroscope'];
const COLOURS = ['#d62728', '#2ca02c', '#1f77b4', '#ff7f0e', '#17becf', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f'];
const TERMINAL = new Set(['done', 'failed', 'aborted', 'interrupted']);

let current = null; // { id, stream, view }
let chart = null;
let onEnd = () => {};
let onView = () => {};

export function isTerminal(state) {
  return TERMINAL.has(state);
}

export function currentId() {
  return current ? current.id : null;
}

export function pick(group, index) {
  if (!group) return undefined;
  return group[index];
}

// Follows session `id` (replacing the one followed before).
export function openSession(id, handlers) {
  onEnd = handlers.onEnd || onEnd;
  onView = handlers.onView || onView;
  if (current && current.id === id && current.stream && !current.stream.closed) return;
  if (current && current.stream) current.stream.close();
  current = { id, stream: null, view: null };
  resetChart();
  $('session-id').textContent = id;
  $('session-msg').textContent = '';
  current.stream = follow(`/v1/sessions/${encodeURIComponent(id)}/events`,
    (name, data) => onEvent(id, name, data),
    (text, ok) => { $('live-note').textContent = ok ? '' : text; });
}

function onEvent(id, name, view) {
  if (!current || current.id !== id) return;
  current.view = view;
  render(view);
  if (view.live) addLive(view.live, view.step);
  onView(view);
  if (name === 'end') onEnd(view);
}

export function render(v) {
  $('state').textContent = v.state;
  $('state').className = 'state state-' + v.state;
  $('steps').textContent = `step ${v.step}/${v.steps}`;
  $('eta').textContent = isTerminal(v.state) ? '' : 'ETA ' + seconds(v.eta_s);
  const progress = $('progress');
  progress.max = Math.max(1, v.steps || 1);
  progress.value = Math.min(v.step || 0, progress.max);
  const waiting = v.state === 'waiting' && v.prompt;
  $('prompt-box').hidden = !waiting;
  $('prompt').textContent = waiting ? v.prompt : '';
  $('confirm').disabled = !waiting;
  $('abort').disabled = isTerminal(v.state);
  let note = v.error || '';
  if (v.stopped_early) note = `stopped early after ${v.stopped_early.after_steps} steps: ${v.stopped_early.reason}`;
  if (v.damaged) note = 'damaged: ' + v.damaged;
  $('session-error').textContent = note;
}

// ---- the convergence plot ----

function resetChart() {
  if (chart) chart.destroy();
  chart = null;
  const canvas = $('live-plot');
  if (typeof Chart !== 'function') {
    $('live-note').textContent = 'Chart.js is not installed on this stand (libjs-chart.js): no plots.';
    return;
  }
  chart = new Chart(canvas, {
    type: 'line',
    data: { datasets: [] },
    options: {
      animation: false,
      responsive: true,
      maintainAspectRatio: false,
      parsing: false,
      scales: {
        x: { type: 'linear', title: { display: true, text: 'steps in the estimate' }, ticks: { precision: 0 } },
        y: { type: 'logarithmic', title: { display: true, text: 'σ (SI units)' } },
      },
      plugins: { legend: { position: 'bottom', labels: { boxWidth: 12 } } },
    },
  });
}

function dataset(label, colour, dashed) {
  let ds = chart.data.datasets.find((d) => d.label === label);
  if (!ds) {
    ds = { label, data: [], borderColor: colour, backgroundColor: colour, borderWidth: 1.5,
      pointRadius: 2, borderDash: dashed ? [6, 4] : [] };
    chart.data.datasets.push(ds);
  }
  return ds;
}

function putPoint(ds, x, y) {
  if (!(y > 0) || !Number.isFinite(y)) return;
  const at = ds.data.findIndex((p) => p.x === x);
  if (at >= 0) ds.data[at] = { x, y };
  else ds.data.push({ x, y });
  ds.data.sort((a, b) => a.x - b.x);
}

function addLive(live, sessionStep) {
  if (!chart) return;
  const x = Number.isFinite(live.steps) ? live.steps : sessionStep;
  TRIADS.forEach((triad, t) => {
    const sigma = live[triad] && live[triad].sigma;
    if (!sigma) return;
    PARAMETERS.forEach(([group, index, name], i) => {
      const label = (t === 0 ? 'acc ' : 'gyro ') + name;
      putPoint(dataset(label, COLOURS[i], t === 1), x, pick(sigma[group], index));
    });
  });
  // [stop_early] targets: one dashed grey line per group, across the steps seen so far.
  const targets = live.targets && (live.targets.accelerometer || live.targets);
  if (targets) {
    for (const group of ['bias', 'scale_error', 'nonorthogonality']) {
      const value = targets[group];
      if (!(value > 0)) continue;
      const ds = dataset('target ' + group, '#555', true);
      ds.pointRadius = 0;
      putPoint(ds, x, value);
      if (ds.data.length === 1) putPoint(ds, 0, value);
    }
  }
  chart.update('none');
}

// ---- buttons ----

export function wireSession() {
  $('confirm').addEventListener('click', () => action('confirm'));
  // One press: aborting stops the table, the safe direction; no second question.
  $('abort').addEventListener('click', () => action('abort'));
}

async function action(name) {
  if (!current) return;
  const msg = $('session-msg');
  msg.textContent = '';
  try {
    const v = await api('POST', `/v1/sessions/${encodeURIComponent(current.id)}/${name}`);
    if (v && v.state) render(v);
  } catch (e) {
    msg.textContent = `${name}: ${e.status ? e.status + ': ' : ''}${e.message}`;
  }
}

export function sessionLabel(v) {
  return el('span', { class: 'state state-' + v.state, text: v.state });
}
