// The API client of the dashboard: the bearer token (from the URL fragment or the sign-in
// form, kept in sessionStorage for this tab only, never in a cookie) and JSON requests.

const TOKEN_KEY = 'standd.token';

export class ApiError extends Error {
  constructor(status, message, body) {
    super(message);
    this.status = status;
    this.body = body;
  }
}

// `#token=…` in the URL: stored, then removed from the address bar and the history so that it
// is not bookmarked or shown. The fragment never reaches the server.
export function takeTokenFromUrl() {
  const m = /(?:^#|&)token=([^&]*)/.exec(location.hash);
  if (!m) return;
  setToken(decodeURIComponent(m[1]));
  history.replaceState(null, '', location.pathname + location.search);
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || '';
}

export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

export function authHeaders() {
  const t = token();
  return t ? { Authorization: 'Bearer ' + t } : {};
}

// One request; resolves with the parsed JSON (or the text of a non-JSON reply), rejects with
// an ApiError carrying the status and the server's {"error"} sentence.
export async function api(method, path, body) {
  const headers = authHeaders();
  const init = { method, headers, cache: 'no-store', credentials: 'omit' };
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let reply;
  try {
    reply = await fetch(path, init);
  } catch (e) {
    throw new ApiError(0, 'standd does not answer (' + e.message + ')', null);
  }
  const text = await reply.text();
  let data = text;
  if ((reply.headers.get('Content-Type') || '').startsWith('application/json')) {
    try {
      data = text ? JSON.parse(text) : null;
    } catch (e) {
      data = null;
    }
  }
  if (!reply.ok) {
    const message = data && typeof data === 'object' && data.error ? data.error : reply.statusText;
    throw new ApiError(reply.status, message, data);
  }
  return data;
}

// A file from the API saved under `filename`: fetched with the token, handed to the browser
// as a blob (a plain link could not carry the Authorization header).
export async function download(path, filename, type) {
  const reply = await fetch(path, { headers: authHeaders(), cache: 'no-store', credentials: 'omit' });
  if (!reply.ok) throw new ApiError(reply.status, reply.statusText, null);
  saveBlob(await reply.blob(), filename, type);
}

export function saveBlob(blob, filename, type) {
  const typed = type ? new Blob([blob], { type }) : blob;
  const url = URL.createObjectURL(typed);
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}
