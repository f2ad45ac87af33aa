// views/execution.js: one execution on an arm (#/executions/EID). GET /v1/executions/{eid} every
// second until its status is final (completed, refused, aborted): the report's measured indices
// against the job's predicted ones (and their relative difference), per-joint RMS current and
// tracking error, waypoint distances, and the telemetry (q and θ, current) plotted.

import { get } from '../api.js';
import { h, replaceChildren, card, muted, errorLine } from '../dom.js';
import * as fmt from '../format.js';
import { jointLines } from '../plots.js';

const FINAL = new Set(['completed', 'refused', 'aborted']);
const METRICS = ['J1', 'J2', 'JT'];
const num = (x) => typeof x === 'number' && Number.isFinite(x);

/** measured / predicted − 1 as a signed percentage; tiny differences keep their digits. */
function relative(diff) {
  if (diff === null) return fmt.DASH;
  const sign = diff > 0 ? '+' : '';
  if (diff !== 0 && Math.abs(diff) < 1e-4) return `${sign}${fmt.sig(diff * 100, 2)} %`;
  return `${sign}${fmt.percent(diff, 2)}`;
}

export function mount(root, [eid], ctx) {
  const base = `/v1/executions/${encodeURIComponent(eid)}`;
  const statusEl = h('span', { id: 'execution-status', class: 'badge' }, 'loading…');
  const reasonEl = h('div', { id: 'execution-reason', class: 'reason' });
  const meta = h('div', { class: 'meta' });
  const reportBox = h('div');
  const telemetryBox = h('div');
  root.append(
    h('div', { class: 'page-head' },
      h('div', null, h('h1', null, 'Execution ', h('span', { class: 'mono' }, eid)), meta),
      h('div', { class: 'page-tools' }, statusEl)),
    reasonEl, reportBox, telemetryBox);

  let alive = true;
  let timer = null;
  let charts = [];
  let telemetrySamples = -1;
  let telemetryAt = 0;
  let reported = false;
  let failures = 0;

  function destroyCharts() {
    for (const c of charts) c.destroy();
    charts = [];
  }

  function renderReport(x) {
    const r = x.report;
    if (!r) {
      replaceChildren(reportBox, card('Report', null,
        muted(FINAL.has(x.status) ? 'No report: the execution did not complete.' : 'The report comes when the last cycle ends.')));
      return;
    }
    reported = true;
    const rows = METRICS.map((m) => {
      const meas = (r.measured || {})[m];
      const pred = (r.predicted || {})[m];
      const diff = num(meas) && num(pred) && pred !== 0 ? meas / pred - 1 : null;
      return h('tr', { dataset: { metric: m } },
        h('th', { scope: 'row' }, m, h('span', { class: 'unit' }, fmt.INDEX_UNITS[m])),
        h('td', { class: 'num measured', dataset: { value: fmt.rawValue(meas) } }, fmt.sig(meas)),
        h('td', { class: 'num predicted', dataset: { value: fmt.rawValue(pred) } }, fmt.sig(pred)),
        h('td', { class: ['num', 'difference', diff !== null && Math.abs(diff) > 0.1 && 'warn'], dataset: { value: fmt.rawValue(diff) } },
          relative(diff)));
    });
    const n = Math.max((r.i_rms || []).length, (r.tracking_error || []).length);
    const jointRows = Array.from({ length: n }, (_, j) => h('tr', { dataset: { joint: String(j) } },
      h('th', { scope: 'row' }, `joint ${j + 1}`),
      h('td', { class: 'num i-rms', dataset: { value: fmt.rawValue((r.i_rms || [])[j]) } }, fmt.sig((r.i_rms || [])[j])),
      h('td', { class: 'num tracking-error', dataset: { value: fmt.rawValue((r.tracking_error || [])[j]) } }, fmt.sig((r.tracking_error || [])[j]))));
    const total = (r.i_rms || []).reduce((a, b) => a + (num(b) ? b : 0), 0);
    const wps = Array.isArray(r.waypoint_distance) ? r.waypoint_distance : [];
    replaceChildren(reportBox,
      h('div', { class: 'two-col' },
        card('Measured against predicted', null,
          h('div', { class: 'table-wrap' },
            h('table', { id: 'report-table', class: 'table' },
              h('thead', null, h('tr', null, h('th', null, 'index'), h('th', { class: 'num' }, 'measured'), h('th', { class: 'num' }, 'predicted'), h('th', { class: 'num' }, 'difference'))),
              h('tbody', null, rows))),
          muted(`Per period, averaged over ${r.cycles ?? '?'} cycle(s). Difference = measured / predicted − 1.`)),
        card('Per joint', null,
          h('div', { class: 'table-wrap' },
            h('table', { id: 'joints-report-table', class: 'table' },
              h('thead', null, h('tr', null, h('th', null, 'joint'), h('th', { class: 'num' }, 'I RMS', h('span', { class: 'unit' }, 'A')), h('th', { class: 'num' }, 'tracking error', h('span', { class: 'unit' }, 'rad RMS')))),
              h('tbody', null, jointRows,
                n > 1 ? h('tr', { class: 'total' }, h('th', { scope: 'row' }, 'total'), h('td', { class: 'num' }, fmt.sig(total)), h('td')) : null))),
          wps.length ? h('div', null,
            h('h3', null, 'Waypoints reached'),
            h('table', { id: 'waypoints-table', class: 'table' },
              h('thead', null, h('tr', null, h('th', null, 'waypoint'), h('th', { class: 'num' }, 'end-effector distance', h('span', { class: 'unit' }, 'mm')))),
              h('tbody', null, wps.map((d, i) => h('tr', null, h('th', { scope: 'row' }, `#${i + 1}`), h('td', { class: 'num', dataset: { value: fmt.rawValue(d) } }, num(d) ? fmt.sig(d * 1000, 3) : fmt.DASH)))))) : null)));
  }

  function renderTelemetry(t) {
    destroyCharts();
    const q = Array.isArray(t.q) ? t.q : [];
    const theta = Array.isArray(t.theta) ? t.theta : [];
    const current = Array.isArray(t.current) ? t.current : [];
    if (!Array.isArray(t.t) || !t.t.length) {
      replaceChildren(telemetryBox, card('Telemetry', null, muted('No telemetry yet.')));
      return;
    }
    // Issue 15: where the arm sends its reference, desired and measured are overlaid.
    const qd = Array.isArray(t.q_d) && t.q_d.length ? t.q_d : null;
    const thetaD = Array.isArray(t.theta_d) && t.theta_d.length ? t.theta_d : null;
    const tau = Array.isArray(t.tau) && t.tau.length ? t.tau : null;
    const tauD = Array.isArray(t.tau_d) && t.tau_d.length ? t.tau_d : null;
    const qEl = h('div', { id: 'plot-telemetry-q', class: 'plot' });
    const iEl = h('div', { id: 'plot-telemetry-current', class: 'plot' });
    const thEl = qd || thetaD ? h('div', { id: 'plot-telemetry-theta', class: 'plot' }) : null;
    const tauEl = tau ? h('div', { id: 'plot-telemetry-tau', class: 'plot' }) : null;
    replaceChildren(telemetryBox, card('Telemetry', { class: 'telemetry-card' },
      muted(`${t.t.length} samples over ${fmt.sig(t.t[t.t.length - 1] - t.t[0], 3)} s, sensor readings (noise included).`),
      h('div', { class: 'plot-grid' },
        h('div', { class: 'plot-cell' }, h('h3', null, qd ? 'link angle: measured q (solid), desired q_d (dashed) [rad]' : 'link angle q (solid) and motor angle θ (dashed) [rad]'), qEl),
        thEl ? h('div', { class: 'plot-cell' }, h('h3', null, 'motor angle: measured θ (solid), desired θ_d (dashed) [rad]'), thEl) : null,
        h('div', { class: 'plot-cell' }, h('h3', null, 'motor current [A]'), iEl),
        tauEl ? h('div', { class: 'plot-cell' }, h('h3', null, 'motor torque: measured τ (solid), feed-forward τ_d (dashed) [N·m]'), tauEl) : null)));
    const sync = `tele-${eid}`;
    charts.push(jointLines(qEl, {
      x: t.t, ys: q, xLabel: 't [s]', yLabel: 'angle [rad]', name: (j) => `q${j + 1}`,
      extra: qd ? [{ name: (j) => `q_d${j + 1}`, ys: qd }] : theta.length ? [{ name: (j) => `θ${j + 1}`, ys: theta }] : [],
      sync, height: 240,
    }));
    if (thEl) {
      charts.push(jointLines(thEl, {
        x: t.t, ys: theta, xLabel: 't [s]', yLabel: 'angle [rad]', name: (j) => `θ${j + 1}`,
        extra: thetaD ? [{ name: (j) => `θ_d${j + 1}`, ys: thetaD }] : [], sync, height: 240,
      }));
    }
    charts.push(jointLines(iEl, { x: t.t, ys: current, xLabel: 't [s]', yLabel: 'current [A]', name: (j) => `i${j + 1}`, sync, height: 240 }));
    if (tauEl) {
      charts.push(jointLines(tauEl, {
        x: t.t, ys: tau, xLabel: 't [s]', yLabel: 'torque [N·m]', name: (j) => `τ${j + 1}`,
        extra: tauD ? [{ name: (j) => `τ_d${j + 1}`, ys: tauD }] : [], sync, height: 240,
      }));
    }
  }

  async function loadTelemetry(x, force) {
    const samples = num(x.telemetry_samples) ? x.telemetry_samples : null;
    if (!force && samples === telemetrySamples) return;
    if (!force && Date.now() - telemetryAt < 3000) return;
    telemetryAt = Date.now();
    telemetrySamples = samples;
    try {
      const t = await get(`${base}/telemetry`);
      if (alive) renderTelemetry(t || {});
    } catch (err) {
      if (alive) replaceChildren(telemetryBox, card('Telemetry', null, errorLine(err)));
    }
  }

  async function tick() {
    let x;
    try {
      x = await get(base);
      failures = 0;
    } catch (err) {
      if (!alive) return;
      if (failures++ === 0) ctx.notify(err, { context: `reading execution ${eid}` });
      statusEl.textContent = statusEl.textContent === 'loading…' ? 'unknown' : statusEl.textContent;
      if (err.status === 404 || err.status === 401 || err.status === 403) {
        replaceChildren(reportBox, errorLine(err));
        return;
      }
      timer = setTimeout(tick, 2000);
      return;
    }
    if (!alive) return;
    const final = FINAL.has(x.status);
    statusEl.textContent = x.status;
    statusEl.className = `badge exec-${x.status}`;
    statusEl.dataset.value = x.status;
    reasonEl.textContent = x.reason || '';
    reasonEl.hidden = !x.reason;
    replaceChildren(meta,
      h('span', null, 'job ', h('a', { href: `#/jobs/${encodeURIComponent(x.job)}`, class: 'mono' }, fmt.shortId(x.job))),
      h('span', null, 'arm ', h('strong', null, x.driver ?? fmt.DASH)),
      h('span', null, `${x.cycles ?? '?'} cycle(s)`),
      x.springs && x.springs.set ? h('span', { id: 'execution-springs', dataset: { value: x.springs.set } }, `springs ${x.springs.set}`) : null,
      h('span', null, `started ${fmt.time(x.created_ms)}`),
      num(x.finished_ms) ? h('span', null, `took ${fmt.duration(x.finished_ms - x.created_ms)}`) : null,
      h('span', null, `${x.telemetry_samples ?? 0} telemetry samples`));
    if (!reported || final) renderReport(x);
    if (num(x.telemetry_samples) && x.telemetry_samples > 0) await loadTelemetry(x, final);
    else if (final) replaceChildren(telemetryBox, card('Telemetry', null, muted('No telemetry was recorded.')));
    if (!alive) return;
    if (!final) timer = setTimeout(tick, 1000);
  }

  tick();
  return () => {
    alive = false;
    clearTimeout(timer);
    destroyCharts();
  };
}
