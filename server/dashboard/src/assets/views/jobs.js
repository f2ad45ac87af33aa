// views/jobs.js: the live job list (#/jobs). GET /v1/jobs for the summaries, then the daemon's
// event stream (GET /v1/events, SSE) keeps every row's state current; a job that appears or
// finishes makes the list read its summary (name, index, savings) again.

import { get, liveEvents } from '../api.js';
import { h, replaceChildren, card, muted, statusBadge } from '../dom.js';
import * as fmt from '../format.js';
import { canSubmit } from '../session.js';

const PAGE = 100;
const FINAL = new Set(['succeeded', 'failed', 'cancelled']);

export function mount(root, params, ctx) {
  const jobs = new Map(); // id -> summary
  let order = []; // ids, newest first
  let next = null;
  let refreshTimer = null;
  let loadedOnce = false;

  const live = h('span', { class: 'live-state', id: 'jobs-live' }, 'connecting…');
  const counts = h('span', { class: 'muted' });
  const tbody = h('tbody');
  const table = h('table', { id: 'jobs-table', class: 'table' },
    h('thead', null, h('tr', null,
      h('th', null, 'status'), h('th', null, 'name'), h('th', null, 'trajectory'), h('th', null, 'actuator'),
      h('th', null, 'index'), h('th', { class: 'num' }, 'saved', h('span', { class: 'unit' }, 'vs rigid')), h('th', { class: 'num' }, 'stiffness', h('span', { class: 'unit' }, 'N·m/rad per joint')),
      h('th', null, 'created'), h('th', null, 'id'))),
    tbody);
  const empty = h('div', { class: 'empty', hidden: true },
    muted('No jobs yet.'),
    canSubmit() ? h('p', null, h('a', { href: '#/submit', 'data-needs': 'submit', class: 'button' }, 'Submit a task')) : null);
  const more = h('button', { type: 'button', class: 'secondary', on: { click: () => loadMore() } }, 'Older jobs');
  const moreBox = h('div', { class: 'more', hidden: true }, more);
  const errorBox = h('div');

  root.append(
    h('div', { class: 'page-head' },
      h('h1', null, 'Jobs'),
      h('div', { class: 'page-tools' }, counts, live,
        h('a', { href: '#/submit', class: 'button', 'data-needs': 'submit' }, 'New task'))),
    card(null, { class: 'flush' }, errorBox, h('div', { class: 'table-wrap' }, table), empty, moreBox),
  );

  function merge(list, append) {
    const ids = [];
    for (const j of list) {
      if (!j || j.id === undefined) continue;
      const id = String(j.id);
      jobs.set(id, { ...(jobs.get(id) || {}), ...j, id });
      ids.push(id);
    }
    if (append) {
      order = order.concat(ids.filter((id) => !order.includes(id)));
    } else {
      // the page just read, then any job the stream added that is not in it (newer ones first)
      const extra = order.filter((id) => !ids.includes(id) && jobs.get(id).created_ms === undefined);
      order = extra.concat(ids);
    }
  }

  async function load() {
    try {
      const answer = await get(`/v1/jobs?limit=${Math.max(PAGE, order.length)}`);
      merge(answer.jobs || [], false);
      if (!loadedOnce) next = answer.next || null;
      loadedOnce = true;
      replaceChildren(errorBox);
      render();
    } catch (err) {
      replaceChildren(errorBox, h('p', { class: 'error-line' }, err.message));
      ctx.notify(err);
    }
  }

  async function loadMore() {
    if (!next) return;
    try {
      const answer = await get(`/v1/jobs?limit=${PAGE}&before=${encodeURIComponent(next)}`);
      merge(answer.jobs || [], true);
      next = answer.next || null;
      render();
    } catch (err) {
      ctx.notify(err);
    }
  }

  function scheduleRefresh() {
    clearTimeout(refreshTimer);
    refreshTimer = setTimeout(load, 400);
  }

  function row(job) {
    const link = `#/jobs/${encodeURIComponent(job.id)}`;
    const savings = typeof job.savings_vs_rigid === 'number' ? job.savings_vs_rigid : null;
    const stiff = Array.isArray(job.stiffness) ? job.stiffness.map((k) => fmt.stiffness(k, { unit: false })).join(' · ') : fmt.DASH;
    const error = job.error && job.error.message ? job.error.message : '';
    // Failed jobs stand out in the list, not only by the colour of their badge.
    const tr = h('tr', { dataset: { jobId: job.id }, class: ['clickable', job.status === 'failed' && 'job-failed'], title: error || null },
      h('td', { class: 'job-status', dataset: { value: job.status || '' } }, job.status === 'failed' ? '✗ ' : null, statusBadge(job.status)),
      h('td', { class: 'job-name' }, h('a', { href: link }, job.name || h('span', { class: 'muted' }, 'unnamed task')),
        error ? h('div', { class: 'row-error' }, error) : null),
      h('td', { class: 'job-trajectory' }, job.trajectory || fmt.DASH),
      h('td', { class: 'job-actuator' }, job.actuator ? job.actuator.toUpperCase() : fmt.DASH),
      h('td', { class: 'job-index', dataset: { value: job.index || '' } }, job.index || fmt.DASH),
      h('td', { class: 'job-savings num', dataset: { value: savings === null ? '' : String(savings) } }, fmt.percent(savings)),
      h('td', { class: 'job-stiffness num', title: Array.isArray(job.stiffness) ? 'N·m/rad per joint' : null }, stiff),
      h('td', { class: 'job-created', title: fmt.time(job.created_ms) }, fmt.ago(job.created_ms)),
      h('td', { class: 'job-id mono' }, h('a', { href: link, title: job.id }, fmt.shortId(job.id))));
    tr.addEventListener('click', (event) => {
      if (event.target.closest('a')) return;
      ctx.go(link);
    });
    return tr;
  }

  function render() {
    replaceChildren(tbody, order.map((id) => row(jobs.get(id))));
    empty.hidden = order.length > 0 || !loadedOnce;
    moreBox.hidden = !next;
    const tally = {};
    for (const id of order) {
      const s = jobs.get(id).status;
      tally[s] = (tally[s] || 0) + 1;
    }
    const parts = [`${order.length} job${order.length === 1 ? '' : 's'}`];
    for (const s of ['running', 'queued', 'failed']) if (tally[s]) parts.push(`${tally[s]} ${s}`);
    counts.textContent = parts.join(' · ');
  }

  function onState(data) {
    if (!data || data.id === undefined) return;
    const id = String(data.id);
    const known = jobs.get(id);
    const update = { id, status: data.status };
    if (data.error) update.error = data.error;
    jobs.set(id, { ...(known || {}), ...update });
    if (!order.includes(id)) order.unshift(id);
    render();
    // a new job has no summary yet; a finished one has its savings now
    if (!known || !known.name || FINAL.has(data.status)) scheduleRefresh();
  }

  const stop = liveEvents('/v1/events', {
    onEvent: (type, data) => {
      if (type === 'ready') load();
      else if (type === 'state') onState(data);
    },
    onStatus: (s, err) => {
      live.className = `live-state live-${s}`;
      live.textContent = { live: '● live', connecting: 'connecting…', down: 'reconnecting…', ended: 'stream ended' }[s] || s;
      live.title = err ? err.message : '';
    },
    onError: (err) => ctx.notify(err),
  });

  load();
  const ticker = setInterval(() => {
    for (const tr of tbody.querySelectorAll('tr')) {
      const job = jobs.get(tr.dataset.jobId);
      const cell = tr.querySelector('.job-created');
      if (job && cell) cell.textContent = fmt.ago(job.created_ms);
    }
    // The stream tells of what this daemon changes; on a shared store (several daemons) another
    // may run a listed job, so unfinished rows are re-read now and then as well.
    if ([...jobs.values()].some((j) => !FINAL.has(j.status))) scheduleRefresh();
  }, 10000);

  return () => {
    stop();
    clearTimeout(refreshTimer);
    clearInterval(ticker);
  };
}
