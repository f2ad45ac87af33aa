// api.js: every call to springtuned. fetch with the bearer token, the API's error document
// turned into an ApiError, and a Server-Sent-Events reader over fetch (EventSource cannot
// send an Authorization header, so text/event-stream is parsed here by hand).

const TOKEN_KEY = 'springtune.token';

/** The token kept for this browser tab ('' when none). */
export function getToken() {
  try {
    return sessionStorage.getItem(TOKEN_KEY) || '';
  } catch {
    return '';
  }
}

export function setToken(token) {
  try {
    if (token) sessionStorage.setItem(TOKEN_KEY, token);
    else sessionStorage.removeItem(TOKEN_KEY);
  } catch {
    // storage disabled: the token lasts as long as the page
  }
}

/** A failed call: `status` (0 when the daemon could not be reached), and the error document's
 *  `code`, `message` and `path` (path only where a field is to blame). */
export class ApiError extends Error {
  constructor(status, code, message, path, request) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.code = code;
    this.path = path;
    this.request = request;
  }
}

let unauthorizedHandler = null;

/** Called with the ApiError of every 401, so the page can ask for a token. */
export function onUnauthorized(handler) {
  unauthorizedHandler = handler;
}

function headersFor(extra) {
  const headers = new Headers(extra || {});
  const token = getToken();
  if (token) headers.set('Authorization', `Bearer ${token}`);
  return headers;
}

async function errorFrom(response, request) {
  let doc = null;
  try {
    doc = await response.json();
  } catch {
    doc = null;
  }
  const e = doc && typeof doc === 'object' && doc.error && typeof doc.error === 'object' ? doc.error : null;
  const message = e && e.message ? String(e.message)
    : `${request}: HTTP ${response.status} ${response.statusText || ''}`.trim();
  const error = new ApiError(response.status, e && e.code ? String(e.code) : `http_${response.status}`,
    message, e && typeof e.path === 'string' ? e.path : undefined, request);
  if (response.status === 401 && unauthorizedHandler) unauthorizedHandler(error);
  return error;
}

/**
 * One JSON call. `body` is an object (sent as JSON) or a string (sent as it is).
 * Resolves to the parsed answer (null for an empty body); rejects with an ApiError.
 */
export async function api(method, path, { body, headers, signal } = {}) {
  const request = `${method} ${path}`;
  const init = { method, headers: headersFor(headers), signal, cache: 'no-store' };
  if (body !== undefined) {
    init.body = typeof body === 'string' ? body : JSON.stringify(body);
    init.headers.set('Content-Type', 'application/json');
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (err) {
    if (err && err.name === 'AbortError') throw err;
    throw new ApiError(0, 'network', `cannot reach springtuned (${request}): ${err && err.message ? err.message : err}`,
      undefined, request);
  }
  if (!response.ok) throw await errorFrom(response, request);
  const text = await response.text();
  if (!text) return null;
  try {
    return JSON.parse(text);
  } catch {
    throw new ApiError(response.status, 'bad_answer', `${request}: the answer is not JSON`, undefined, request);
  }
}

export const get = (path, opts) => api('GET', path, opts);
export const post = (path, body, opts) => api('POST', path, { ...opts, body });
export const del = (path, opts) => api('DELETE', path, opts);

/** A static file of the dashboard (examples); no token needed. */
export async function getAsset(path) {
  let response;
  try {
    response = await fetch(path, { cache: 'no-store' });
  } catch (err) {
    throw new ApiError(0, 'network', `cannot load ${path}: ${err.message || err}`, undefined, `GET ${path}`);
  }
  if (!response.ok) throw await errorFrom(response, `GET ${path}`);
  return response.json();
}

/**
 * Parses a text/event-stream body into frames {event, data, id}: `field: value` lines, a blank
 * line ends a frame, lines starting with ':' are comments (keep-alives). Line ends may be
 * \n, \r\n or \r. Frames without data are not dispatched (the SSE rules).
 */
export class SseParser {
  constructor(onFrame) {
    this.onFrame = onFrame;
    this.buffer = '';
    this.reset();
  }

  reset() {
    this.event = '';
    this.data = [];
    this.id = undefined;
  }

  push(chunk) {
    this.buffer += chunk;
    let start = 0;
    for (;;) {
      const cr = this.buffer.indexOf('\r', start);
      const lf = this.buffer.indexOf('\n', start);
      let end;
      let next;
      if (cr < 0 && lf < 0) break;
      if (cr >= 0 && (lf < 0 || cr < lf)) {
        // a lone \r at the end of the chunk may be the first half of \r\n: wait for more
        if (cr === this.buffer.length - 1) break;
        end = cr;
        next = this.buffer[cr + 1] === '\n' ? cr + 2 : cr + 1;
      } else {
        end = lf;
        next = lf + 1;
      }
      this.line(this.buffer.slice(start, end));
      start = next;
    }
    this.buffer = this.buffer.slice(start);
  }

  line(line) {
    if (line === '') {
      if (this.data.length) this.onFrame({ event: this.event || 'message', data: this.data.join('\n'), id: this.id });
      this.reset();
      return;
    }
    if (line[0] === ':') return;
    const colon = line.indexOf(':');
    const field = colon < 0 ? line : line.slice(0, colon);
    let value = colon < 0 ? '' : line.slice(colon + 1);
    if (value[0] === ' ') value = value.slice(1);
    if (field === 'event') this.event = value;
    else if (field === 'data') this.data.push(value);
    else if (field === 'id') this.id = value;
  }
}

/**
 * Reads an SSE stream of the API. `onEvent(type, data)` gets each frame, data JSON-parsed when
 * it parses. Resolves when the server ends the stream; rejects with an ApiError when the call
 * fails (or the AbortError of `signal`).
 */
export async function readEvents(path, { onEvent, onOpen, signal } = {}) {
  const request = `GET ${path}`;
  const headers = headersFor({ Accept: 'text/event-stream' });
  let response;
  try {
    response = await fetch(path, { headers, signal, cache: 'no-store' });
  } catch (err) {
    if (err && err.name === 'AbortError') throw err;
    throw new ApiError(0, 'network', `cannot reach springtuned (${request}): ${err && err.message ? err.message : err}`,
      undefined, request);
  }
  if (!response.ok) throw await errorFrom(response, request);
  if (onOpen) onOpen();
  const parser = new SseParser(({ event, data }) => {
    let value = data;
    try {
      value = JSON.parse(data);
    } catch {
      // not JSON: hand over the text
    }
    onEvent(event, value);
  });
  const reader = response.body.getReader();
  const decoder = new TextDecoder();
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    parser.push(decoder.decode(value, { stream: true }));
  }
  parser.push(decoder.decode());
  parser.push('\n\n'); // a last frame without its blank line
}

/**
 * Keeps an SSE stream open: reconnects after it ends or fails (1 s doubling to 30 s), until
 * stopped. `onStatus('live' | 'connecting' | 'down', error?)`. 401/403/404 stop it (a retry
 * would fail the same way). Returns stop().
 */
export function liveEvents(path, { onEvent, onStatus, onError, shouldReconnect } = {}) {
  const controller = new AbortController();
  let stopped = false;
  let delay = 1000;
  let timer = null;

  const run = async () => {
    if (stopped) return;
    if (onStatus) onStatus('connecting');
    try {
      await readEvents(path, {
        signal: controller.signal,
        onOpen: () => {
          delay = 1000;
          if (onStatus) onStatus('live');
        },
        onEvent,
      });
      if (stopped) return;
      if (shouldReconnect && !shouldReconnect()) {
        if (onStatus) onStatus('ended');
        return;
      }
    } catch (err) {
      if (stopped || (err && err.name === 'AbortError')) return;
      if (onStatus) onStatus('down', err);
      if (err instanceof ApiError && [401, 403, 404].includes(err.status)) {
        if (onError) onError(err);
        return;
      }
    }
    timer = setTimeout(run, delay);
    delay = Math.min(delay * 2, 30000);
  };
  run();
  return () => {
    stopped = true;
    clearTimeout(timer);
    controller.abort();
  };
}
