// session.js: who the page speaks for. The token (sessionStorage `springtune.token`), the roles
// GET /v1/whoami grants it, and the `hidden` attribute of every control marked
// data-needs="submit" (a read token sees no submit, cancel or dispatch control).

import { get, getToken, setToken } from './api.js';
import { onNeedsElement } from './dom.js';

const WRITE_ROLES = ['submit', 'admin'];

const state = { auth: false, roles: [] };

export const canSubmit = () => state.roles.some((r) => WRITE_ROLES.includes(r));

// an element made for the submit role is hidden from the start when the token lacks it
onNeedsElement((el) => {
  if (el.dataset.needs === 'submit') el.hidden = !canSubmit();
});

/** Hides (or shows) every [data-needs="submit"] element under `root`. */
export function applyRoles(root = document) {
  const allowed = canSubmit();
  for (const el of root.querySelectorAll('[data-needs="submit"]')) {
    if (el.hidden === allowed) el.hidden = !allowed;
  }
}

function setRoles(auth, list) {
  state.auth = auth;
  state.roles = list;
  const text = list.length ? list.join(', ') : 'none';
  const role = document.getElementById('role');
  if (role) {
    role.textContent = text;
    role.title = auth ? 'roles of this token' : 'the daemon runs open (no tokens)';
  }
  applyRoles();
}

/** Asks the daemon which roles the current token has. Rejects with the ApiError (roles: none). */
export async function refreshRoles() {
  try {
    const who = await get('/v1/whoami');
    const list = who && Array.isArray(who.roles) ? who.roles.map(String) : [];
    setRoles(Boolean(who && who.auth), list);
    return list;
  } catch (err) {
    setRoles(false, []);
    throw err;
  }
}

/** Keeps a new token (empty: none) and refreshes the roles. */
export async function useToken(token) {
  setToken(token.trim());
  return refreshRoles();
}

export { getToken };

/** Keeps hidden attributes right for controls that views add later. */
export function watchRoles() {
  const observer = new MutationObserver((records) => {
    for (const r of records) {
      for (const node of r.addedNodes) {
        if (node.nodeType !== 1) continue;
        if (node.matches('[data-needs="submit"]')) node.hidden = !canSubmit();
        applyRoles(node);
      }
    }
  });
  observer.observe(document.body, { childList: true, subtree: true });
}
