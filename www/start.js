// The start view: a plan from GET /v1/plans (its duration and observability shown), a DUT and
// a label; Start is POST /v1/sessions. A daemon without the plans route (404) gets a plan
// name field instead of the list.

import { api } from './api.js';
import { $, clear, el, seconds } from './dom.js';

let plans = [];

export async function loadPlans() {
  const slot = clear($('plan-slot'));
  try {
    const reply = await api('GET', '/v1/plans');
    plans = (reply && reply.plans) || [];
    const select = el('select', { id: 'plan', 'data-testid': 'plan', required: true });
    for (const p of plans) {
      const label = p.error ? `${p.name} — unusable here` : `${p.name} (${seconds(p.duration_s)})`;
      select.append(el('option', { value: p.name, disabled: Boolean(p.error), text: label }));
    }
    const firstUsable = plans.find((p) => !p.error);
    if (firstUsable) select.value = firstUsable.name;
    select.addEventListener('change', () => showPlan(select.value));
    slot.append(select);
    showPlan(select.value);
  } catch (e) {
    plans = [];
    // A daemon without /v1/plans: the operator names the plan.
    slot.append(el('input', { id: 'plan', 'data-testid': 'plan', required: true, autocomplete: 'off',
      placeholder: 'plan name, e.g. quick', list: 'plan-names' }));
    clear($('plan-info')).append(el('p', { class: 'muted',
      text: e.status === 404 ? 'This daemon does not list its plans; type a plan name from its plans_dirs.'
        : 'Plans could not be listed: ' + e.message }));
  }
}

function showPlan(name) {
  const info = clear($('plan-info'));
  const p = plans.find((x) => x.name === name);
  if (!p) return;
  if (p.error) {
    info.append(el('p', { class: 'error', text: p.error }));
    return;
  }
  info.append(el('p', { text: p.description || '' }));
  const facts = el('dl', { class: 'facts' },
    el('div', {}, el('dt', { text: 'steps' }), el('dd', { text: p.steps ?? '—' })),
    el('div', {}, el('dt', { text: 'duration' }), el('dd', { 'data-testid': 'plan-duration', text: seconds(p.duration_s) })),
    el('div', {}, el('dt', { text: 'calibrates' }), el('dd', { text: (p.triads || []).join(', ') || '—' })),
    el('div', {}, el('dt', { text: 'source' }), el('dd', { class: 'mono', text: p.source || '—' })));
  for (const [triad, o] of Object.entries(p.observability || {})) {
    const missing = (o.unobservable || []).length ? 'unobservable: ' + o.unobservable.join(', ') : 'all 9 observable';
    facts.append(el('div', {}, el('dt', { text: triad }), el('dd', { text: `rank ${o.rank ?? '—'}; ${missing}` })));
  }
  info.append(facts);
}

export function wireStart(onStarted) {
  $('start-form').addEventListener('submit', async (ev) => {
    ev.preventDefault();
    const msg = $('start-msg');
    msg.textContent = '';
    const plan = $('plan').value.trim();
    if (!plan) {
      msg.textContent = 'choose a plan';
      return;
    }
    const body = { plan };
    const dut = $('dut').value.trim();
    const label = $('label').value.trim();
    if (dut) body.dut = dut;
    if (label) body.label = label;
    $('start').disabled = true;
    try {
      const session = await api('POST', '/v1/sessions', body);
      onStarted(session);
    } catch (e) {
      msg.textContent = e.status ? `${e.status}: ${e.message}` : e.message;
    } finally {
      $('start').disabled = false;
    }
  });
}
