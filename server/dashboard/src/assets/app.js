// app.js: the page's entry point. The header (nav, token field, roles), the hash router that
// mounts one view at a time (each view returns its clean-up: streams, timers, charts), and
// the wiring of 401s and other failures to #notice.

import { ApiError, onUnauthorized } from './api.js';
import { refreshRoles, useToken, getToken, watchRoles, applyRoles } from './session.js';
import { showNotice, clearNotice, askForToken } from './notice.js';
import { h, card } from './dom.js';
import * as jobs from './views/jobs.js';
import * as submit from './views/submit.js';
import * as job from './views/job.js';
import * as drivers from './views/drivers.js';
import * as execution from './views/execution.js';

const ROUTES = [
  { pattern: /^#\/jobs\/?$/, view: jobs, nav: 'nav-jobs', title: 'Jobs' },
  { pattern: /^#\/submit\/?$/, view: submit, nav: 'nav-submit', title: 'Submit' },
  { pattern: /^#\/jobs\/([^/]+)\/?$/, view: job, nav: 'nav-jobs', title: 'Job' },
  { pattern: /^#\/drivers\/?$/, view: drivers, nav: 'nav-drivers', title: 'Drivers' },
  { pattern: /^#\/executions\/([^/]+)\/?$/, view: execution, nav: 'nav-drivers', title: 'Execution' },
];

const ctx = {
  notify: (error, opts) => showNotice(error, opts),
  go: (hash) => {
    if (location.hash === hash) route();
    else location.hash = hash;
  },
};

let current = null;
let tokenNeeded = false; // the daemon answered 401 to whoami: no view can read anything

/** The page shown instead of a view while the daemon wants a (valid) token. */
function tokenPage(main) {
  main.append(card('A token is needed', { class: 'token-needed' },
    h('p', null, 'This springtuned runs with --tokens: every call needs a bearer token. Enter yours in the ',
      h('strong', null, 'Token'), ' field above and press ', h('strong', null, 'Save'), '.'),
    h('p', { class: 'muted' }, 'The token stays in this browser tab only (sessionStorage). A read token sees the jobs, arms and executions; a submit or admin token may also submit, cancel and dispatch.')));
  askForToken();
  return null;
}

function route() {
  const hash = location.hash || '#/jobs';
  const match = ROUTES.map((r) => ({ r, m: hash.match(r.pattern) })).find((x) => x.m);
  if (!match) {
    location.replace('#/jobs');
    return;
  }
  if (current && current.cleanup) {
    try {
      current.cleanup();
    } catch (err) {
      console.warn('view clean-up failed', err);
    }
  }
  current = null;
  const main = document.getElementById('view');
  main.textContent = '';
  main.dataset.view = match.r.title.toLowerCase();
  for (const id of ['nav-jobs', 'nav-submit', 'nav-drivers']) {
    const a = document.getElementById(id);
    if (a) a.classList.toggle('active', id === match.r.nav);
  }
  document.title = `${match.r.title} · springtune`;
  if (tokenNeeded) {
    tokenPage(main);
    return;
  }
  const params = match.m.slice(1).map(decodeURIComponent);
  const cleanup = match.r.view.mount(main, params, ctx);
  current = { hash, cleanup };
  applyRoles(main);
}

/** Reads the roles; a 401 means the views wait for a token. */
async function checkRoles(context) {
  try {
    await refreshRoles();
    tokenNeeded = false;
    return true;
  } catch (err) {
    tokenNeeded = err instanceof ApiError && err.status === 401;
    showNotice(err, { context });
    return false;
  }
}

function setupHeader() {
  const form = document.getElementById('token-form');
  const input = document.getElementById('token');
  input.value = getToken();
  input.addEventListener('input', () => input.classList.remove('wanted'));
  form.addEventListener('submit', async (event) => {
    event.preventDefault();
    input.classList.remove('wanted');
    try {
      await useToken(input.value);
      tokenNeeded = false;
      clearNotice();
    } catch (err) {
      tokenNeeded = err instanceof ApiError && err.status === 401;
      showNotice(err, { context: 'checking the token' });
    }
    route(); // the views read again with the new token
  });
  document.getElementById('notice-close').addEventListener('click', clearNotice);
}

async function start() {
  setupHeader();
  watchRoles();
  // a token that stops working mid-session (revoked, daemon restarted with other tokens)
  onUnauthorized(() => document.getElementById('token').classList.add('wanted'));
  window.addEventListener('hashchange', route);
  await checkRoles('GET /v1/whoami');
  route();
}

start();
