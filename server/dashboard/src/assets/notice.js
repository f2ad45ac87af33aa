// notice.js: the page-wide error line (#notice) for calls that failed outside a form: the error
// document's message, with the call and code beside it; a 401 also asks for a token.

import { ApiError } from './api.js';

export function showNotice(error, { context } = {}) {
  const bar = document.getElementById('notice-bar');
  const notice = document.getElementById('notice');
  const detail = document.getElementById('notice-detail');
  if (!bar || !notice) return;
  let message = error && error.message ? error.message : String(error);
  const parts = [];
  if (error instanceof ApiError) {
    if (error.status === 401) {
      message = `${message}: this daemon needs a token; enter it above and press Save`;
      askForToken();
    }
    if (error.status) parts.push(`HTTP ${error.status}`);
    if (error.code) parts.push(error.code);
    if (error.request) parts.push(error.request);
  }
  if (context && !parts.includes(context)) parts.unshift(context);
  notice.textContent = message;
  if (detail) detail.textContent = parts.join(' · ');
  bar.hidden = false;
  bar.classList.remove('flash');
  void bar.offsetWidth; // restart the highlight
  bar.classList.add('flash');
}

export function clearNotice() {
  const bar = document.getElementById('notice-bar');
  const notice = document.getElementById('notice');
  const detail = document.getElementById('notice-detail');
  if (notice) notice.textContent = '';
  if (detail) detail.textContent = '';
  if (bar) bar.hidden = true;
}

export function askForToken() {
  const token = document.getElementById('token');
  if (!token) return;
  token.classList.add('wanted');
  token.focus();
}
