// A session's event stream (GET /v1/sessions/{id}/events, text/event-stream).
// Without a token the browser's EventSource does the work (it reconnects with Last-Event-ID
// by itself). EventSource cannot send an Authorization header, so with a token the stream is
// read through fetch() and parsed here, and reconnects send Last-Event-ID themselves.
// Either way the stream ends for good at event "end" or at close().

import { authHeaders, token } from './api.js';

const EVENT_NAMES = ['state', 'step', 'end', 'prompt', 'warning', 'message'];

// The event stream format of the HTML standard, fed with text as it arrives.
export class SseParser {
  constructor(onEvent) {
    this.onEvent = onEvent;
    this.buffer = '';
    this.lastId = '';
    this.retryMs = null;
    this.event = '';
    this.data = [];
  }

  push(text) {
    this.buffer += text;
    for (;;) {
      const at = this.buffer.search(/[\r\n]/);
      if (at < 0) return;
      // A '\r' as the last character may be the first half of "\r\n": wait for the next chunk.
      if (this.buffer[at] === '\r' && at === this.buffer.length - 1) return;
      const width = this.buffer[at] === '\r' && this.buffer[at + 1] === '\n' ? 2 : 1;
      const line = this.buffer.slice(0, at);
      this.buffer = this.buffer.slice(at + width);
      this.line(line);
    }
  }

  line(line) {
    if (line === '') return this.dispatch();
    if (line[0] === ':') return; // a comment (": keepalive")
    const colon = line.indexOf(':');
    const field = colon < 0 ? line : line.slice(0, colon);
    let value = colon < 0 ? '' : line.slice(colon + 1);
    if (value[0] === ' ') value = value.slice(1);
    if (field === 'event') this.event = value;
    else if (field === 'data') this.data.push(value);
    else if (field === 'id' && !value.includes('\0')) this.lastId = value;
    else if (field === 'retry' && /^\d+$/.test(value)) this.retryMs = Number(value);
  }

  dispatch() {
    const event = this.event || 'message';
    const data = this.data;
    this.event = '';
    this.data = [];
    if (data.length === 0) return;
    this.onEvent({ event, data: data.join('\n'), id: this.lastId });
  }
}

// Follows `path`; `onEvent(name, object, id)` per event, `onStatus(text, ok)` on connection
// changes. Returns { close() }.
export function follow(path, onEvent, onStatus) {
  const handle = { closed: false, close() {} };
  const deliver = (name, text, id) => {
    let data = null;
    try {
      data = JSON.parse(text);
    } catch (e) {
      onStatus('an event that is not JSON was ignored', false);
      return;
    }
    onEvent(name, data, id);
    if (name === 'end') handle.close();
  };
  if (!token() && typeof EventSource === 'function') followWithEventSource(path, handle, deliver, onStatus);
  else followWithFetch(path, handle, deliver, onStatus);
  return handle;
}

function followWithEventSource(path, handle, deliver, onStatus) {
  let source = null;
  let timer = null;
  const open = () => {
    source = new EventSource(path);
    source.onopen = () => onStatus('live', true);
    source.onerror = () => {
      if (handle.closed) return;
      onStatus('event stream lost; reconnecting', false);
      // A refused stream (404, 5xx) is not retried by the browser: start a new one later.
      if (source.readyState === EventSource.CLOSED) timer = setTimeout(open, 2000);
    };
    for (const name of EVENT_NAMES) {
      source.addEventListener(name, (e) => deliver(name, e.data, e.lastEventId));
    }
  };
  handle.close = () => {
    handle.closed = true;
    clearTimeout(timer);
    if (source) source.close();
  };
  open();
}

function followWithFetch(path, handle, deliver, onStatus) {
  const controller = new AbortController();
  let lastId = '';
  let delayMs = 1000;
  handle.close = () => {
    handle.closed = true;
    controller.abort();
  };
  const run = async () => {
    while (!handle.closed) {
      const parser = new SseParser((e) => deliver(e.event, e.data, e.id));
      parser.lastId = lastId;
      try {
        const headers = { ...authHeaders(), Accept: 'text/event-stream' };
        if (lastId) headers['Last-Event-ID'] = lastId;
        const reply = await fetch(path, { headers, cache: 'no-store', credentials: 'omit', signal: controller.signal });
        if (reply.status === 401 || reply.status === 404) {
          onStatus('event stream refused: ' + reply.status, false);
          handle.closed = true;
          return;
        }
        if (!reply.ok || !reply.body) throw new Error('status ' + reply.status);
        onStatus('live', true);
        delayMs = 1000;
        const reader = reply.body.pipeThrough(new TextDecoderStream()).getReader();
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          parser.push(value);
          lastId = parser.lastId;
          if (parser.retryMs !== null) delayMs = parser.retryMs;
        }
      } catch (e) {
        if (handle.closed) return;
        onStatus('event stream lost (' + e.message + '); reconnecting', false);
      }
      if (handle.closed) return;
      await new Promise((resolve) => setTimeout(resolve, delayMs));
      delayMs = Math.min(delayMs * 2, 10000);
    }
  };
  run();
}
