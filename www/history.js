// The history view: every session (GET /v1/sessions) with state, outcome, DUT, plan and
// station, filtered by a text (any of id, DUT, plan, label) and by outcome. A row opens the
// session.

import { $, clear, el } from './dom.js';

let sessions = [];
let station = '';
let onOpen = () => {};

export function setHistory(list, stationName) {
  sessions = Array.isArray(list) ? list : [];
  station = stationName || '';
  renderHistory();
}

export function wireHistory(open) {
  onOpen = open;
  $('history-filter').addEventListener('input', renderHistory);
  $('history-outcome').addEventListener('change', renderHistory);
}

function matches(s, text, outcome) {
  if (outcome === '-' && s.outcome) return false;
  if (outcome && outcome !== '-' && s.outcome !== outcome) return false;
  if (!text) return true;
  return [s.id, s.dut, s.plan, s.label, s.state].some((v) => String(v || '').toLowerCase().includes(text));
}

function renderHistory() {
  const text = $('history-filter').value.trim().toLowerCase();
  const outcome = $('history-outcome').value;
  const body = clear($('history').tBodies[0]);
  const rows = sessions
    .filter((s) => matches(s, text, outcome))
    .sort((a, b) => String(b.created || '').localeCompare(String(a.created || '')));
  for (const s of rows) {
    const open = el('a', { href: '#session-view', 'data-session': s.id, text: s.id,
      onclick: (e) => { e.preventDefault(); onOpen(s.id); $('session-view').scrollIntoView(); } });
    body.append(el('tr', { 'data-session': s.id },
      el('th', { scope: 'row' }, open),
      el('td', {}, el('span', { class: 'state state-' + s.state, text: s.state })),
      el('td', {}, s.outcome ? el('span', { class: 'verdict verdict-' + s.outcome, text: s.outcome }) : '—'),
      el('td', { text: s.dut || '—' }),
      el('td', { text: s.plan || '—' }),
      el('td', { text: s.label || '' }),
      el('td', { text: s.station || station }),
      el('td', { class: 'mono', text: s.created || '' })));
  }
  if (!rows.length) body.append(el('tr', {}, el('td', { colspan: 8, class: 'muted', text: 'no sessions' })));
}
