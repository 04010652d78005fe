// The dashboard's entry point: sign-in, the polling of the stand and the session list, and
// which session the session and result views follow. Everything comes from the public API
// (docs/api.md); there is no private endpoint.

import { api, setToken, takeTokenFromUrl, token } from './api.js';
import { $ } from './dom.js';
import { setHistory, wireHistory } from './history.js';
import { clearResult, showResult, wireAdev } from './result.js';
import { currentId, isTerminal, openSession, render, wireSession } from './session.js';
import { renderStand, setCommanded, wireReset } from './stand.js';
import { loadPlans, wireStart } from './start.js';

const STAND_EVERY_MS = 1000;
const SESSIONS_EVERY_MS = 5000;

let station = '';
let standTimer = null;
let sessionsTimer = null;
let started = false;

function setLink(text, ok) {
  const link = $('link');
  link.textContent = text;
  link.className = 'link ' + (ok ? 'ok' : 'bad');
}

function showSignin(message) {
  clearTimeout(standTimer);
  clearTimeout(sessionsTimer);
  started = false;
  $('signin').hidden = false;
  $('main').classList.add('locked');
  $('signin-error').textContent = message || '';
  setLink('sign-in needed', false);
  $('signin-token').focus();
}

function failed(e) {
  if (e.status === 401) {
    showSignin(token() ? 'The token was not accepted.' : '');
    return true;
  }
  setLink(e.status ? `standd: ${e.status} ${e.message}` : e.message, false);
  return false;
}

async function pollStand() {
  try {
    const stand = await api('GET', '/v1/stand');
    station = stand.station || station;
    renderStand(stand);
    setLink('connected', true);
  } catch (e) {
    if (failed(e)) return;
  }
  standTimer = setTimeout(pollStand, STAND_EVERY_MS);
}

async function refreshSessions() {
  try {
    const reply = await api('GET', '/v1/sessions');
    const list = (reply && reply.sessions) || [];
    setHistory(list, station);
    return list;
  } catch (e) {
    failed(e);
    return null;
  }
}

async function pollSessions() {
  const list = await refreshSessions();
  if (list === null && !started) return;
  // A session started elsewhere (standctl, another browser) is followed here too.
  const running = (list || []).find((s) => !isTerminal(s.state));
  if (running && running.id !== currentId()) follow(running.id);
  sessionsTimer = setTimeout(pollSessions, SESSIONS_EVERY_MS);
}

function follow(id) {
  clearResult('Session ' + id + ' has no result yet.');
  openSession(id, {
    onView: (view) => setCommanded(view.row),
    onEnd: (view) => {
      refreshSessions();
      if (view.state === 'done') showResult(view.id);
      else clearResult(`Session ${view.id} ended ${view.state}: no result.`);
    },
  });
}

async function begin() {
  try {
    const stand = await api('GET', '/v1/stand');
    station = stand.station || '';
    $('signin').hidden = true;
    $('main').classList.remove('locked');
    renderStand(stand);
    setLink('connected', true);
  } catch (e) {
    failed(e);
    return;
  }
  started = true;
  standTimer = setTimeout(pollStand, STAND_EVERY_MS);
  loadPlans();
  const list = (await refreshSessions()) || [];
  const latest = list.slice().sort((a, b) => String(b.created || '').localeCompare(String(a.created || '')));
  const running = latest.find((s) => !isTerminal(s.state));
  if (running || latest[0]) follow((running || latest[0]).id);
  else clearResult();
  sessionsTimer = setTimeout(pollSessions, SESSIONS_EVERY_MS);
}

function wire() {
  $('signin').addEventListener('submit', (ev) => {
    ev.preventDefault();
    setToken($('signin-token').value.trim());
    $('signin-token').value = '';
    begin();
  });
  wireReset(() => { clearTimeout(standTimer); pollStand(); });
  wireStart((session) => {
    render(session);
    follow(session.id);
    refreshSessions();
    $('session-view').scrollIntoView({ block: 'start' });
  });
  wireSession();
  wireHistory((id) => follow(id));
  wireAdev();
}

takeTokenFromUrl();
wire();
begin();
