// The stand view: each axis (GET /v1/stand, polled), the IMU and the links; Reset when an
// axis holds a latched fault (POST /v1/stand/reset).

import { api } from './api.js';
import { $, clear, el, fmt, yesNo } from './dom.js';

// The commanded angle per axis: /v1/stand has none, so it is the latest finished step's
// (the session's `step` events carry cmd_deg), shown until the next one.
const commanded = {};
let lastStand = null;

export function setCommanded(row) {
  if (!row || typeof row.cmd_deg !== 'object' || row.cmd_deg === null) return;
  for (const [axis, deg] of Object.entries(row.cmd_deg)) commanded[axis] = deg;
  if (lastStand) renderStand(lastStand);
}

export function renderStand(stand) {
  lastStand = stand;
  $('station').textContent = stand.station ? '· ' + stand.station : '';
  const table = stand.table || {};
  const axes = table.axes || {};
  const body = clear($('axes').tBodies[0]);
  let faulted = false;
  // The config's order (axis_order), not the JSON object's.
  const order = Array.isArray(table.axis_order) ? table.axis_order.filter((n) => n in axes) : Object.keys(axes);
  for (const name of order) {
    const a = axes[name];
    faulted = faulted || a.fault === true;
    const cmd = a.commanded_deg ?? commanded[name];
    body.append(
      el('tr', { 'data-axis': name },
        el('th', { scope: 'row', text: name }),
        el('td', { class: 'num', 'data-testid': 'encoder-' + name, text: fmt(a.encoder_deg, 7) }),
        el('td', { class: 'num', 'data-testid': 'commanded-' + name, text: fmt(cmd, 7) }),
        el('td', {}, yesNo(a.in_position)),
        el('td', {}, a.fault ? el('span', { class: 'bad', text: a.watchdog ? 'latched (watchdog)' : 'latched' })
          : yesNo(a.fault, false)),
        el('td', {}, yesNo(a.interlock_ok))));
  }
  $('reset').disabled = !faulted;
  renderLinks(stand);
  renderImu(stand.imu || {});
}

function renderLinks(stand) {
  const table = stand.table || {};
  const imu = stand.imu || {};
  const link = imu.link || {};
  const box = clear($('stand-links'));
  box.append(
    el('span', { class: 'pill ' + (table.connected ? 'ok' : 'bad'), 'data-testid': 'table-link' },
      'table ' + (table.connected ? 'connected' : 'down' + (table.error ? ': ' + table.error : ''))),
    el('span', { class: 'pill ' + (link.state === 'streaming' ? 'ok' : 'bad'), 'data-testid': 'imu-link' },
      'IMU ' + (link.state || 'unknown') + (link.last_error ? ': ' + link.last_error : '')),
    el('span', { class: 'pill muted' }, 'Modbus errors ' + (table.modbus_errors ?? '—')));
}

function renderImu(imu) {
  const rows = [
    ['source', imu.source],
    ['rate', imu.rate_hz === undefined ? undefined : fmt(imu.rate_hz, 5) + ' Hz'],
    ['samples', imu.samples],
    ['frames', imu.frames],
    ['errors', imu.errors],
    ['lost', imu.lost],
    ['last sample', imu.last_sample_age_s === undefined || imu.last_sample_age_s === null
      ? '—' : fmt(imu.last_sample_age_s, 3) + ' s ago'],
  ];
  // The latest sample's values, where the daemon reports them.
  const latest = imu.latest || imu.last_sample;
  if (latest && typeof latest === 'object') {
    for (const [k, v] of Object.entries(latest)) rows.push([k, Array.isArray(v) ? v.map((x) => fmt(x)).join(', ') : fmt(v)]);
  }
  if (imu.last_error) rows.push(['last error', imu.last_error]);
  const dl = clear($('imu'));
  for (const [k, v] of rows) dl.append(el('div', {}, el('dt', { text: k }), el('dd', { text: v ?? '—' })));
}

export function wireReset(refresh) {
  $('reset').addEventListener('click', async () => {
    const msg = $('reset-msg');
    msg.textContent = 'resetting…';
    $('reset').disabled = true;
    try {
      const r = await api('POST', '/v1/stand/reset');
      msg.textContent = 'cleared: ' + ((r && r.cleared) || []).join(', ');
    } catch (e) {
      const still = e.body && e.body.still_faulted;
      msg.textContent = still ? 'still faulted: ' + still.map((s) => s.axis + ' (' + s.reason + ')').join('; ') : e.message;
    }
    refresh();
  });
}
