// The result view: each parameter with sigma, unit, limit and verdict (GET …/result); the
// evidence — the solutions with encoder and with commanded angles side by side, and per
// position the commanded and encoder angles and the accelerometer's residual; downloads
// (result.json, positions.csv, a step's samples, JUnit XML); the Allan deviation of a step.

import { api, authHeaders, download, saveBlob } from './api.js';
import { $, clear, el, fmt } from './dom.js';
import { PARAMETERS, pick } from './session.js';
import { adevPlot, parseNpy } from './adev.js';

const TRIADS = ['accelerometer', 'gyroscope'];
const UNITS = { accelerometer: { bias: 'm/s²' }, gyroscope: { bias: 'rad/s' } };

let shown = null; // { id, result, csv }

export function clearResult(note) {
  shown = null;
  clear($('result-summary')).append(el('p', { class: 'muted', text: note || 'No result yet.' }));
  clear($('result').tBodies[0]);
  clear($('downloads'));
  clear($('variants'));
  clear($('positions'));
  clear($('adev-step'));
}

export async function showResult(id) {
  let result;
  try {
    result = await api('GET', `/v1/sessions/${encodeURIComponent(id)}/result`);
  } catch (e) {
    clearResult(`No result for ${id}: ${e.message}`);
    return;
  }
  let csv = '';
  try {
    csv = await api('GET', `/v1/sessions/${encodeURIComponent(id)}/positions.csv`);
  } catch (e) {
    csv = '';
  }
  shown = { id, result, csv: typeof csv === 'string' ? csv : '' };
  renderSummary(id, result);
  renderParameters(result);
  renderDownloads(id, result);
  renderVariants(result);
  renderPositions(result, parseCsv(shown.csv));
}

function identifiable(triad) {
  return triad && triad.identifiable !== false && triad.bias;
}

function renderSummary(id, result) {
  const rec = result.record || {};
  const box = clear($('result-summary'));
  const outcome = rec.outcome || '—';
  box.append(
    el('p', {},
      el('span', { class: 'verdict verdict-' + outcome, 'data-testid': 'outcome', text: outcome }),
      ` session ${id}` + (rec.dut ? `, DUT ${rec.dut}` : '') + (rec.station ? ` on ${rec.station}` : '') +
      `, ${rec.steps_done ?? '?'} of ${rec.steps ?? '?'} steps, ${result.method || ''} with ${result.angles || ''} angles`),
    // (append() would write a null as the text "null".)
    rec.reason ? el('p', { class: 'muted', text: rec.reason }) : '');
  for (const triad of TRIADS) {
    const t = result[triad];
    if (t && t.identifiable === false) box.append(el('p', { class: 'muted', text: `${triad}: ${t.reason || 'not identifiable'}` }));
  }
}

function judged(rec, triad, name) {
  return ((rec && rec.parameters) || []).find((p) => p.triad === triad && p.parameter === name);
}

function renderParameters(result) {
  const body = clear($('result').tBodies[0]);
  for (const triad of TRIADS) {
    const t = result[triad];
    if (!identifiable(t)) continue;
    for (const [group, index, name] of PARAMETERS) {
      const value = pick(t[group], index);
      const sigma = pick(t.sigma && t.sigma[group], index);
      const j = judged(result.record, triad, name);
      const verdict = j ? (j.pass ? 'pass' : 'fail') : '';
      body.append(el('tr', {
        'data-param': `${triad}.${name}`,
        // The JSON number as JavaScript reads it: String() gives the shortest text that reads
        // back to the same double.
        'data-value': typeof value === 'number' ? String(value) : '',
        'data-sigma': typeof sigma === 'number' ? String(sigma) : '',
      },
      el('th', { scope: 'row', text: `${triad}.${name}` }),
      el('td', { class: 'num', text: typeof value === 'number' ? fmt(value) : 'not estimated' }),
      el('td', { class: 'num', text: fmt(sigma, 3) }),
      el('td', { text: (UNITS[triad] || {})[group] || '1' }),
      el('td', { class: 'num', text: j ? fmt(j.limit, 3) : '—' }),
      el('td', {}, verdict ? el('span', { class: verdict === 'pass' ? 'ok' : 'bad', text: verdict }) : '—')));
    }
  }
}

function renderDownloads(id, result) {
  const box = clear($('downloads'));
  const base = `/v1/sessions/${encodeURIComponent(id)}`;
  const failed = (e) => { $('adev-msg').textContent = 'download failed: ' + e.message; };
  box.append(
    el('button', { type: 'button', 'data-testid': 'download-result', text: 'result.json',
      onclick: () => download(base + '/result', `${id}-result.json`, 'application/json').catch(failed) }),
    el('button', { type: 'button', 'data-testid': 'download-positions', text: 'positions.csv',
      onclick: () => download(base + '/positions.csv', `${id}-positions.csv`, 'text/csv').catch(failed) }),
    el('button', { type: 'button', 'data-testid': 'download-junit', text: 'JUnit XML',
      onclick: () => saveBlob(new Blob([junit(result)]), `${id}-junit.xml`, 'application/xml') }),
    el('button', { type: 'button', 'data-testid': 'download-samples', text: 'samples of step',
      onclick: () => {
        const n = $('adev-step').value;
        if (n !== '') download(`${base}/samples/${n}.npy`, `${id}-step${n}.npy`, 'application/octet-stream').catch(failed);
      } }));
  const steps = (result.record && result.record.steps_done) || 0;
  const select = clear($('adev-step'));
  for (let n = 0; n < steps; ++n) select.append(el('option', { value: n, text: n }));
}

function renderVariants(result) {
  const table = clear($('variants'));
  const variants = [{ method: result.method, angles: result.angles, accelerometer: result.accelerometer,
    gyroscope: result.gyroscope }].concat(result.variants || []);
  table.append(el('caption', { text: 'Each method with encoder and with commanded angles' }),
    el('thead', {}, el('tr', {}, el('th', { text: 'parameter' }),
      variants.map((v) => el('th', { text: `${v.method} ${v.angles}` })))));
  const body = el('tbody');
  for (const triad of TRIADS) {
    if (!identifiable(result[triad])) continue;
    for (const [group, index, name] of PARAMETERS) {
      body.append(el('tr', {}, el('th', { scope: 'row', text: `${triad}.${name}` }),
        variants.map((v) => el('td', { class: 'num', text: identifiable(v[triad]) ? fmt(pick(v[triad][group], index), 5) : '—' }))));
    }
  }
  table.append(body);
}

export function parseCsv(text) {
  const lines = text.split(/\r?\n/).filter((l) => l.trim() && !l.startsWith('#'));
  if (lines.length < 2) return [];
  const head = lines[0].split(',').map((s) => s.trim());
  return lines.slice(1).map((line) => {
    const cells = line.split(',');
    const row = {};
    head.forEach((h, i) => { row[h] = (cells[i] || '').trim(); });
    return row;
  });
}

// |x̂| − g per static position, x̂ = matrix · (y − bias) (result.json's compensation).
function normResidual(acc, row, g) {
  const y = [Number(row.acc_x), Number(row.acc_y), Number(row.acc_z)];
  if (!acc || !acc.compensation || y.some((v) => !Number.isFinite(v)) || !(g > 0)) return null;
  const { matrix, bias } = acc.compensation;
  const d = y.map((v, i) => v - bias[i]);
  const x = matrix.map((r) => r[0] * d[0] + r[1] * d[1] + r[2] * d[2]);
  return Math.hypot(x[0], x[1], x[2]) - g;
}

function renderPositions(result, rows) {
  const table = clear($('positions'));
  if (!rows.length) return;
  const axes = Object.keys(rows[0]).filter((k) => /^cmd_.+_deg$/.test(k)).map((k) => k.slice(4, -4));
  table.append(el('caption', { text: 'Per position: commanded and encoder angle (°), their difference (″), residual |x̂|−g (m/s²)' }),
    el('thead', {}, el('tr', {}, el('th', { text: 'step' }),
      axes.map((a) => [el('th', { text: `${a} cmd` }), el('th', { text: `${a} enc` }), el('th', { text: 'Δ″' })]),
      el('th', { text: 'residual' }))));
  const body = el('tbody');
  const g = result.site && result.site.gravity_mps2;
  for (const row of rows) {
    const staticRow = !row.kind || row.kind === 'static';
    const res = staticRow && identifiable(result.accelerometer) ? normResidual(result.accelerometer, row, g) : null;
    body.append(el('tr', { 'data-step': row.index },
      el('th', { scope: 'row', text: row.index ?? '' }),
      axes.map((a) => {
        const cmd = Number(row[`cmd_${a}_deg`]);
        const enc = Number(row[`enc_${a}_deg`]);
        return [el('td', { class: 'num', text: fmt(cmd, 8) }), el('td', { class: 'num', text: fmt(enc, 8) }),
          el('td', { class: 'num', text: fmt((enc - cmd) * 3600, 3) })];
      }),
      el('td', { class: 'num', text: fmt(res, 3) })));
  }
  table.append(body);
}

function xml(text) {
  return String(text ?? '').replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&apos;' }[c]));
}

// The JUnit XML of `standctl result ID --junit FILE` (docs/api.md): one testcase a judged
// parameter and one for the session's outcome.
export function junit(result) {
  const rec = result.record || {};
  const cases = ((rec.parameters) || []).map((p) => ({
    classname: `calstand.${p.triad}`, name: p.parameter,
    failure: p.pass ? null : (p.value === null ? 'not estimated' : `|${p.value}| > ${p.limit}`),
  }));
  cases.push({ classname: 'calstand.session', name: 'outcome',
    failure: rec.outcome === 'pass' ? null : `outcome ${rec.outcome}: ${rec.reason || ''}` });
  const failures = cases.filter((c) => c.failure).length;
  const counts = `tests="${cases.length}" failures="${failures}" errors="0"`;
  let x = `<?xml version="1.0" encoding="UTF-8"?>\n<testsuites name="calstand" ${counts}>\n`;
  x += `  <testsuite name="${xml(rec.id)}" ${counts} timestamp="${xml(rec.ended)}" hostname="${xml(rec.station)}">\n    <properties>\n`;
  for (const key of ['id', 'dut', 'label', 'station', 'plan', 'software_version', 'config_sha256', 'started', 'ended', 'outcome', 'reason']) {
    if (rec[key]) x += `      <property name="${key}" value="${xml(rec[key])}"/>\n`;
  }
  x += '    </properties>\n';
  for (const c of cases) {
    x += `    <testcase classname="${xml(c.classname)}" name="${xml(c.name)}" time="0"`;
    x += c.failure ? `>\n      <failure type="limit" message="${xml(c.failure)}"/>\n    </testcase>\n` : '/>\n';
  }
  return x + '  </testsuite>\n</testsuites>\n';
}

export function wireAdev() {
  $('adev-go').addEventListener('click', async () => {
    if (!shown) return;
    const n = $('adev-step').value;
    if (n === '') return;
    const msg = $('adev-msg');
    msg.textContent = 'loading samples…';
    try {
      const reply = await fetch(`/v1/sessions/${encodeURIComponent(shown.id)}/samples/${n}.npy`,
        { headers: authHeaders(), cache: 'no-store', credentials: 'omit' });
      if (!reply.ok) throw new Error('status ' + reply.status);
      const array = parseNpy(await reply.arrayBuffer());
      msg.textContent = `${array.rows} samples`;
      adevPlot($('adev-plot'), array);
    } catch (e) {
      msg.textContent = 'no Allan deviation: ' + e.message;
    }
  });
}
