// dom.js: tiny helpers to build elements without innerHTML (no markup strings, CSP friendly),
// and the pieces every view shares: cards, muted notes, error lines, status badges.

/**
 * h('td', {class: 'num', dataset: {value: '1'}}, 'text', child, [more, children])
 * Attributes: `class`, `dataset` (object), `hidden`/`disabled`/`checked`/`selected` (booleans),
 * `on` ({event: handler}), `value`, anything else via setAttribute (null/false leaves it out).
 */
let needsHook = null;

/** Called for every element made with a data-needs attribute (session.js hides it at once). */
export function onNeedsElement(fn) {
  needsHook = fn;
}

export function h(tag, attrs, ...children) {
  const el = document.createElement(tag);
  if (attrs) {
    for (const [key, value] of Object.entries(attrs)) {
      if (value === null || value === undefined || value === false) continue;
      if (key === 'class') el.className = Array.isArray(value) ? value.filter(Boolean).join(' ') : value;
      else if (key === 'dataset') Object.assign(el.dataset, value);
      else if (key === 'on') for (const [ev, fn] of Object.entries(value)) el.addEventListener(ev, fn);
      else if (key === 'value') el.value = value;
      else if (key === 'checked' || key === 'selected' || key === 'disabled' || key === 'hidden') el[key] = Boolean(value);
      else el.setAttribute(key, value === true ? '' : String(value));
    }
  }
  append(el, children);
  if (needsHook && el.dataset.needs) needsHook(el);
  return el;
}

function append(el, children) {
  for (const child of children) {
    if (child === null || child === undefined || child === false) continue;
    if (Array.isArray(child)) append(el, child);
    else if (child instanceof Node) el.appendChild(child);
    else el.appendChild(document.createTextNode(String(child)));
  }
}

/** Replaces the children of `el`. */
export function replaceChildren(el, ...children) {
  el.textContent = '';
  append(el, children);
  return el;
}

/** A card: a titled section of a page. */
export function card(title, attrs, ...children) {
  return h('section', { ...attrs, class: ['card', attrs && attrs.class] },
    title ? h('h2', null, title) : null, ...children);
}

/** A short "what to do" line in a card (no data). */
export function muted(text, attrs) {
  return h('p', { ...attrs, class: ['muted', attrs && attrs.class] }, text);
}

/** An inline error line (a failed call inside a card). */
export function errorLine(error, attrs) {
  return h('p', { ...attrs, class: ['error-line', attrs && attrs.class], role: 'alert' },
    error && error.message ? error.message : String(error));
}

/** A job's (or an execution's) status as a coloured badge. */
export function statusBadge(status, attrs) {
  return h('span', { ...attrs, class: ['badge', `status-${status}`, `exec-${status}`, attrs && attrs.class] }, status || '?');
}
