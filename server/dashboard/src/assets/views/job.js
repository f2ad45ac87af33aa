// views/job.js: one job (#/jobs/ID). Its state (live from GET /v1/jobs/{id}/events), the optimal
// springs, the comparison with rigid, K_min, K_max, the best catalogue spring and the best
// sinusoid (table and bar chart of the energy saved), the trajectory over one period, the index
// against K per joint, the solver's objective by iteration (live while it runs), cancel, and
// dispatch to a connected arm with the list of the job's executions. Joints are labelled by the
// result's `joint_names` (URDF joint names; "joint1", ... for a planar arm), else "joint 1", ...;
// the result's `warnings` are listed above the springs. Issue 15: the dispatch chooses the
// springs (optimal, rigid, K_min, K_max, catalogue or custom K per joint) and offers only arms
// of the job's joint count; "Runs on the arm" compares measured and predicted J and I_RMS per
// spring set (GET /v1/jobs/{id}/executions: the paper's Table IV from one job, table and bar
// chart); the task as submitted (GET /v1/jobs/{id}/task) is shown, with "Edit and resubmit".

import { get, post, del, liveEvents } from '../api.js';
import { h, replaceChildren, card, muted, errorLine, statusBadge } from '../dom.js';
import * as fmt from '../format.js';
import { jointLines, sweepChart, barChart, objectiveChart } from '../plots.js';
import { setDraft } from './submit.js';

const FINAL = new Set(['succeeded', 'failed', 'cancelled']);
const INDICES = ['J1', 'J2', 'JT'];
export const LABELS = {
  optimal: 'optimal',
  rigid: 'rigid',
  stiffness_min: 'K_min',
  stiffness_max: 'K_max',
  catalogue: 'best catalogue spring',
  sinusoid: 'sinusoid',
};
const LABEL_HELP = {
  optimal: 'the optimal springs',
  rigid: 'no spring (SEA: K → ∞; PEA: K = 0)',
  stiffness_min: 'every joint at its lower stiffness bound',
  stiffness_max: 'every joint at its upper stiffness bound',
  catalogue: 'the best springs of the lab\'s catalogue',
  sinusoid: 'the best single-harmonic trajectory through the same waypoints, with its own optimal springs',
};

const num = (x) => typeof x === 'number' && Number.isFinite(x);

/** The label of joint j (0-based) of a result: its name, else "joint j+1". */
export function jointName(r, j) {
  const names = r && Array.isArray(r.joint_names) ? r.joint_names : [];
  return typeof names[j] === 'string' && names[j] !== '' ? names[j] : `joint ${j + 1}`;
}

function numCell(value, text, cls) {
  return h('td', { class: ['num', cls], dataset: { value: fmt.rawValue(value) } }, text);
}

function savingsOf(entry, rigid, index) {
  const j = entry && entry.indices ? entry.indices[index] : null;
  const r = rigid && rigid.indices ? rigid.indices[index] : null;
  if (!num(j) || !num(r) || r === 0) return null;
  return 1 - j / r;
}

export function mount(root, [id], ctx) {
  const base = `/v1/jobs/${encodeURIComponent(id)}`;
  let job = null;
  let charts = [];
  let live = null; // the live objective chart while running
  let stopStream = null;
  let poll = null;
  let alive = true;
  let lastProgress = null;

  const statusEl = h('span', { id: 'job-status', class: 'badge' }, 'loading…');
  const title = h('h1', null, 'Job ', h('span', { class: 'mono' }, fmt.shortId(id)));
  const meta = h('div', { class: 'meta' });
  const actions = h('div', { class: 'page-tools' });
  const liveState = h('span', { class: 'live-state' });
  const body = h('div', { class: 'job-body' });
  root.append(h('div', { class: 'page-head' }, h('div', null, title, meta), h('div', { class: 'page-tools' }, liveState, statusEl, actions)), body);

  function destroyCharts() {
    for (const c of charts) c.destroy();
    charts = [];
    if (live) live.destroy();
    live = null;
  }

  function setStatus(status) {
    statusEl.textContent = status;
    statusEl.className = `badge status-${status}`;
    statusEl.dataset.value = status;
  }

  function renderHeader() {
    setStatus(job.status);
    const r = job.result || {};
    if (r.name) title.replaceChildren(document.createTextNode(r.name.length > 90 ? `${r.name.slice(0, 88)}…` : r.name));
    if (r.name) title.title = r.name;
    replaceChildren(meta,
      h('span', { class: 'mono', title: 'job id' }, job.id),
      h('span', null, `created ${fmt.time(job.created_ms)}`),
      num(job.started_ms) && num(job.created_ms) ? h('span', null, `waited ${fmt.duration(job.started_ms - job.created_ms)}`) : null,
      num(job.finished_ms) && num(job.started_ms) ? h('span', null, `ran ${fmt.duration(job.finished_ms - job.started_ms)}`) : null,
      num(job.attempts) && job.attempts > 1 ? h('span', null, `${job.attempts} attempts`) : null);
    replaceChildren(actions);
    if (!FINAL.has(job.status)) {
      actions.append(h('button', { id: 'cancel-button', type: 'button', class: 'danger', 'data-needs': 'submit', on: { click: cancel } }, 'Cancel'));
    }
    if (job.result) {
      actions.append(h('button', { type: 'button', class: 'secondary', on: { click: download } }, 'Download result'));
    }
  }

  function download() {
    const blob = new Blob([JSON.stringify(job.result, null, 2)], { type: 'application/json' });
    const url = URL.createObjectURL(blob);
    const a = h('a', { href: url, download: `springtune-${job.id}.json` });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }

  async function cancel(event) {
    const button = event.currentTarget;
    button.disabled = true;
    try {
      const answer = await del(base);
      if (answer && answer.status) setStatus(answer.status);
      await load();
    } catch (err) {
      ctx.notify(err, { context: 'cancelling the job' });
      button.disabled = false;
    }
  }

  // ---- the sections ----

  function springsCard(r) {
    const pea = r.actuator === 'pea';
    const rows = (r.stiffness || []).map((k, j) => {
      const pj = (r.per_joint || [])[j] || {};
      return h('tr', { dataset: { joint: String(j), jointName: jointName(r, j) } },
        h('th', { scope: 'row', class: 'joint-label' }, h('span', { class: 'swatch', dataset: { j: String(j % 8) } }), jointName(r, j)),
        h('td', { class: ['num', 'spring-stiffness', k === null && 'rigid'], dataset: { value: fmt.rawValue(k) } }, fmt.stiffness(k)),
        pea ? h('td', { class: 'num spring-preload', dataset: { value: fmt.rawValue((r.preload || [])[j]) } }, fmt.preload((r.preload || [])[j])) : null,
        INDICES.map((name) => numCell(pj[name], fmt.sig(pj[name]), name === r.index ? 'optimised' : null)));
    });
    return card('Optimal springs', { class: 'springs-card' },
      h('div', { class: 'table-wrap' },
        h('table', { id: 'springs-table', class: 'table' },
          h('thead', null, h('tr', null,
            h('th', null, 'joint'), h('th', { class: 'num' }, 'stiffness'), pea ? h('th', { class: 'num' }, 'preload') : null,
            INDICES.map((name) => h('th', { class: ['num', name === r.index && 'optimised'] }, name, h('span', { class: 'unit' }, fmt.INDEX_UNITS[name]))))),
          h('tbody', null, rows))),
      muted(`Per-joint indices at the optimum; ${r.index} is the one optimised.`));
  }

  function warningsCard(r) {
    const list = Array.isArray(r.warnings) ? r.warnings.filter((w) => w !== null && w !== undefined && w !== '') : [];
    if (!list.length) return null;
    return card(`Warnings (${list.length})`, { class: 'warnings-card' },
      h('ul', { id: 'job-warnings', class: 'warnings' }, list.map((w) => h('li', null, typeof w === 'string' ? w : JSON.stringify(w)))));
  }

  function summaryCard(r) {
    const s = r.solver || {};
    const items = [
      ['saved vs rigid', h('strong', { class: 'big', id: 'job-savings', dataset: { value: fmt.rawValue(r.savings_vs_rigid) } }, fmt.percent(r.savings_vs_rigid)), `of ${r.index}`],
    ];
    if (r.savings_vs_sinusoid !== undefined) {
      items.push(['saved vs best sinusoid', h('strong', { class: 'big' }, fmt.percent(r.savings_vs_sinusoid)), 'same waypoints']);
    }
    const dl = h('dl', { class: 'facts' },
      h('dt', null, 'index'), h('dd', null, `${r.index}`),
      h('dt', null, 'actuator'), h('dd', null, (r.actuator || '').toUpperCase()),
      INDICES.map((name) => [h('dt', null, `${name} at optimum`), h('dd', { class: 'num' }, fmt.indexValue((r.indices || {})[name], name))]),
      h('dt', null, 'solver'), h('dd', null, [s.status, num(s.iterations) ? `${s.iterations} iterations` : null, num(s.harmonics) ? `${s.harmonics} harmonics` : null, num(s.time_ms) ? fmt.duration(s.time_ms) : null].filter(Boolean).join(' · ')),
      r.integration ? [h('dt', null, 'integration'), h('dd', null, `${r.integration.samples} samples${r.integration.converged === false ? ' (not converged)' : ''}`)] : null);
    return card('Summary', { class: 'summary-card' },
      h('div', { class: 'kpis' }, items.map(([label, value, note]) => h('div', { class: 'kpi' }, h('div', { class: 'kpi-label' }, label), value, h('div', { class: 'kpi-note' }, note)))),
      dl,
      Array.isArray(s.notes) && s.notes.length ? h('ul', { class: 'notes' }, s.notes.map((n) => h('li', null, n))) : null,
      s.message ? muted(`optimiser: ${s.message}`) : null);
  }

  function comparisonCard(r, later) {
    const entries = Array.isArray(r.comparison) ? r.comparison : [];
    const n = (r.stiffness || []).length;
    const pea = r.actuator === 'pea';
    const rigid = entries.find((e) => e.label === 'rigid');
    const rows = entries.map((e) => {
      const save = savingsOf(e, rigid, r.index);
      return h('tr', { dataset: { label: e.label }, class: e.label === 'optimal' ? 'highlight' : null, title: LABEL_HELP[e.label] || null },
        h('th', { scope: 'row' }, LABELS[e.label] || e.label),
        Array.from({ length: n }, (_, j) => {
          const k = (e.stiffness || [])[j];
          return h('td', { class: 'num stiffness', dataset: { value: fmt.rawValue(k), joint: String(j) } }, fmt.stiffness(k, { unit: false }));
        }),
        pea ? Array.from({ length: n }, (_, j) => numCell((e.preload || [])[j], fmt.sig((e.preload || [])[j]), 'preload')) : null,
        INDICES.map((name) => numCell((e.indices || {})[name], fmt.sig((e.indices || {})[name]), [`index-${name}`, name === r.index && 'optimised'].filter(Boolean).join(' '))),
        numCell(save, fmt.percent(save), 'savings'));
    });
    const plot = h('div', { id: 'plot-savings', class: 'plot' });
    const values = entries.map((e) => {
      const s = savingsOf(e, rigid, r.index);
      return s === null ? null : s * 100;
    });
    later.push(() => charts.push(barChart(plot, {
      labels: entries.map((e) => LABELS[e.label] || e.label),
      values,
      yLabel: `${r.index} saved vs rigid [%]`,
      format: (v) => (v === null || v === undefined ? '—' : fmt.percent(v / 100)),
      colors: entries.map((e, i) => (e.label === 'optimal' ? '#2563eb' : values[i] !== null && values[i] < 0 ? '#f87171' : '#93c5fd')),
      clamp: [-100, 100],
      height: 230,
    })));
    return card('Comparison', { class: 'comparison-card' },
      h('div', { class: 'table-wrap' },
        h('table', { id: 'comparison-table', class: 'table' },
          h('thead', null,
            h('tr', null,
              h('th', null, 'springs'),
              Array.from({ length: n }, (_, j) => h('th', { class: 'num joint-label', dataset: { joint: String(j) } }, `K ${jointName(r, j)}`, h('span', { class: 'unit' }, 'N·m/rad'))),
              pea ? Array.from({ length: n }, (_, j) => h('th', { class: 'num joint-label' }, `preload ${jointName(r, j)}`, h('span', { class: 'unit' }, 'rad'))) : null,
              INDICES.map((name) => h('th', { class: ['num', name === r.index && 'optimised'] }, name, h('span', { class: 'unit' }, fmt.INDEX_UNITS[name]))),
              h('th', { class: 'num' }, `${r.index} saved`, h('span', { class: 'unit' }, 'vs rigid')))),
          h('tbody', null, rows))),
      h('h3', null, `Energy saved against rigid (${r.index})`),
      plot,
      muted('Bars beyond ±100 % are cut at the edge; the label gives the value. "rigid" is the joint without a spring; the sinusoid is a different trajectory, with its own optimal springs.'));
  }

  function trajectoryCard(r, later) {
    const tr = r.trajectory;
    if (!tr || !Array.isArray(tr.t)) return card('Trajectory over one period', null, muted('The result carries no trajectory samples.'));
    const plots = [
      ['q', 'plot-q', 'q', 'link angle q [rad]'],
      ['qd', 'plot-qd', 'q̇', 'link speed q̇ [rad/s]'],
      ['theta', 'plot-theta', 'θ', 'motor angle θ [rad]'],
      ['tau', 'plot-tau', 'τ', 'motor torque τ [N·m]'],
    ];
    const sync = `traj-${id}`;
    const cells = plots.map(([key, elId, sym, label]) => {
      const el = h('div', { id: elId, class: 'plot' });
      if (Array.isArray(tr[key])) {
        later.push(() => charts.push(jointLines(el, { x: tr.t, ys: tr[key], xLabel: 't [s]', yLabel: label, name: (j) => `${sym} ${jointName(r, j)}`, sync, height: 210 })));
      }
      return h('div', { class: 'plot-cell' }, h('h3', null, label), Array.isArray(tr[key]) ? el : muted('not in the result'));
    });
    return card('Trajectory over one period', { class: 'trajectory-card' },
      muted(`period ${fmt.sig(tr.period)} s, ${tr.t.length} samples${r.actuator === 'pea' ? '; PEA: θ = q' : ''}`),
      h('div', { class: 'plot-grid' }, cells));
  }

  function sweepCard(r, later) {
    const sweeps = Array.isArray(r.stiffness_sweep) ? r.stiffness_sweep : [];
    if (!sweeps.length) return card(`${r.index} against the stiffness`, null, muted('No sweep in the result (output.sweep_points is 0).'));
    const unit = fmt.INDEX_UNITS[r.index];
    const cells = sweeps.map((sw, j) => {
      const el = h('div', { id: `plot-sweep-${j}`, class: 'plot' });
      const k = (r.stiffness || [])[j];
      const jOpt = ((r.per_joint || [])[j] || {})[r.index];
      if (sw && Array.isArray(sw.stiffness) && Array.isArray(sw[r.index])) {
        later.push(() => charts.push(sweepChart(el, { stiffness: sw.stiffness, values: sw[r.index], indexName: `${r.index}, ${jointName(r, j)}`, unit, kOpt: k, jOpt, height: 230 })));
      }
      return h('div', { class: 'plot-cell' },
        h('h3', { class: 'joint-label' }, `${jointName(r, j)}: optimum ${fmt.stiffness(k)}`),
        el);
    });
    return card(`${r.index} against the stiffness, per joint`, { class: 'sweep-card' },
      muted('Each joint\'s index against the stiffness of its own spring over its bounds (log K axis); the red point is the optimum.'),
      h('div', { class: 'plot-grid' }, cells));
  }

  function objectiveCard(r, later) {
    const hist = r && r.solver ? r.solver.history : null;
    const box = h('div', { class: 'objective-box' });
    if (hist && Array.isArray(hist.iteration) && hist.iteration.length) {
      const el = h('div', { id: 'plot-objective', class: 'plot' });
      box.append(el);
      later.push(() => charts.push(objectiveChart(el, hist, { height: 240 })));
      const last = hist.iteration[hist.iteration.length - 1];
      box.append(muted(`${hist.iteration.length} evaluations up to iteration ${last}, over ${new Set(hist.harmonics || []).size || '?'} harmonic count(s) (h); a dashed line marks where a new harmonic count starts.`));
    } else if (r && r.solver && r.solver.iterations === 0) {
      box.append(h('p', { class: 'closed-form' }, 'No iterations: the springs of this task are solved in closed form (only optimize tasks iterate).'));
    } else {
      box.append(muted('The solver reported no iteration history.'));
    }
    return card('Solver objective by iteration', { class: 'objective-card' }, box);
  }

  function liveObjectiveCard() {
    const box = h('div', { class: 'objective-box', id: 'objective-live' },
      muted(job.status === 'queued' ? 'Queued: the objective appears here once the solver runs.' : 'Waiting for the solver\'s iterations… (fourier and samples tasks have none: they are solved in closed form)'));
    return card('Solver objective by iteration (live)', { class: 'objective-card' }, box);
  }

  function appendProgress(p) {
    if (!p || !num(p.iteration)) return;
    if (lastProgress && lastProgress.iteration === p.iteration && lastProgress.harmonics === p.harmonics) return;
    lastProgress = p;
    const box = document.getElementById('objective-live');
    if (!box) return;
    if (!live) {
      replaceChildren(box);
      const el = h('div', { id: 'plot-objective', class: 'plot' });
      const note = h('p', { class: 'muted', id: 'objective-latest' });
      box.append(el, note);
      live = objectiveChart(el, { iteration: [], objective: [], infeasibility: [], harmonics: [] }, { height: 240 });
    }
    live.append(p);
    const note = document.getElementById('objective-latest');
    if (note) note.textContent = `iteration ${p.iteration} · ${p.harmonics} harmonic(s) · objective ${fmt.sig(p.objective)} · infeasibility ${fmt.sig(p.infeasibility, 2)}`;
  }

  function dispatchCard(r) {
    const joints = Array.isArray(r.stiffness) ? r.stiffness.length : null;
    const select = h('select', { id: 'dispatch-driver', 'data-needs': 'submit' }, h('option', { value: '' }, 'loading arms…'));
    const hasCatalogue = (r.comparison || []).some((e) => e.label === 'catalogue');
    const springs = h('select', { id: 'dispatch-springs', 'data-needs': 'submit' },
      ['optimal', 'rigid', 'stiffness_min', 'stiffness_max'].concat(hasCatalogue ? ['catalogue'] : []).concat(['custom'])
        .map((v) => h('option', { value: v }, v === 'custom' ? 'custom K per joint' : LABELS[v] || v)));
    const custom = h('input', { id: 'dispatch-custom', type: 'text', placeholder: r.actuator === 'pea' ? 'K:preload, … per joint' : 'K per joint, e.g. 0.2, 0.1', hidden: true, 'data-needs': 'submit' });
    springs.addEventListener('change', () => { custom.hidden = springs.value !== 'custom'; });
    const hidden = h('p', { class: 'muted', id: 'dispatch-hidden' });
    const cycles = h('input', { id: 'dispatch-cycles', type: 'number', min: '1', max: '100000', step: '1', value: '1', 'data-needs': 'submit' });
    const button = h('button', { id: 'dispatch-button', type: 'button', class: 'primary', 'data-needs': 'submit', disabled: true }, 'Dispatch');
    const refresh = h('button', { type: 'button', class: 'secondary small', 'data-needs': 'submit', title: 'read the connected arms again' }, '↻');
    const status = h('div', { class: 'form-status' });

    async function loadDrivers() {
      try {
        const list = await get('/v1/drivers');
        const all = Array.isArray(list) ? list : [];
        // An arm of another joint count cannot run this job: not offered.
        const drivers = joints === null ? all : all.filter((d) => d.joints === joints);
        hidden.textContent = all.length > drivers.length
          ? `${all.length - drivers.length} connected arm(s) of another joint count not offered (the job has ${joints}).` : '';
        const keep = select.value;
        replaceChildren(select, drivers.length ? null : h('option', { value: '' }, all.length ? 'no arm of this joint count' : 'no arm connected'),
          drivers.map((d) => h('option', { value: d.name },
            `${d.name} — ${d.state || '?'}, ${d.joints ?? '?'} joint(s), ${(d.actuator || '').toUpperCase()}`)));
        if (drivers.some((d) => d.name === keep)) select.value = keep;
        else {
          const idle = drivers.find((d) => d.state === 'idle');
          if (idle) select.value = idle.name;
        }
        button.disabled = !drivers.length;
      } catch (err) {
        replaceChildren(select, h('option', { value: '' }, 'arms unavailable'));
        replaceChildren(status, errorLine(err));
        ctx.notify(err, { context: 'reading the arms' });
      }
    }

    refresh.addEventListener('click', loadDrivers);
    button.addEventListener('click', async () => {
      replaceChildren(status);
      const driver = select.value;
      if (!driver) {
        replaceChildren(status, errorLine('Choose a connected arm.'));
        return;
      }
      const n = Number(cycles.value);
      const body = { driver, cycles: Number.isFinite(n) && cycles.value !== '' ? n : 1 };
      if (springs.value === 'custom') {
        const items = custom.value.split(',').map((x) => x.trim()).filter((x) => x !== '');
        body.springs = items.map((x) => {
          if (r.actuator === 'pea') {
            const [k, q] = x.split(':');
            return { stiffness: Number(k), preload: Number(q || 0) };
          }
          return x === 'rigid' ? null : Number(x);
        });
      } else if (springs.value !== 'optimal') {
        body.springs = springs.value;
      }
      button.disabled = true;
      try {
        const answer = await post(`${base}/dispatch`, body);
        ctx.go(`#/executions/${encodeURIComponent(answer.execution)}`);
      } catch (err) {
        replaceChildren(status, errorLine(err));
        ctx.notify(err, { context: 'dispatching the job' });
        button.disabled = false;
      }
    });
    loadDrivers();
    return card('Run on an arm', { class: 'dispatch-card', 'data-needs': 'submit' },
      muted('Sends the job\'s motor reference to a connected arm driver, which checks it against the arm and runs it.'),
      h('div', { class: 'row' },
        h('div', { class: 'field wide' }, h('label', { for: 'dispatch-driver' }, 'arm'), h('div', { class: 'with-button' }, select, refresh)),
        h('div', { class: 'field narrow' }, h('label', { for: 'dispatch-cycles' }, 'cycles'), cycles),
        h('div', { class: 'field button-field' }, button)),
      h('div', { class: 'row' },
        h('div', { class: 'field wide' }, h('label', { for: 'dispatch-springs' }, 'springs'), springs, custom)),
      muted('Other springs than the optimal ones: the motor reference and the predicted indices are re-planned for them on the same link trajectory.'),
      hidden,
      status);
  }

  // The job's runs on arms, as the paper's Table IV: per spring set, measured against predicted.
  function runsCard(r, later) {
    const box = h('div', { id: 'runs-box' }, muted('loading the runs…'));
    const index = r.index || 'J1';
    get(`${base}/executions`).then((answer) => {
      if (!alive) return;
      const done = (answer && Array.isArray(answer.executions) ? answer.executions : [])
        .filter((e) => e.status === 'completed' && e.report).reverse();
      if (!done.length) {
        replaceChildren(box, muted('No completed run yet: dispatch the job with different springs to compare them.'));
        return;
      }
      const setName = (e) => {
        const s = e.springs || {};
        const ks = Array.isArray(s.springs) ? s.springs.map((x) => (x.rigid ? 'rigid' : fmt.sig(x.stiffness))).join(' · ') : '';
        return s.set === 'custom' ? `K = ${ks}` : `${LABELS[s.set] || s.set || 'optimal'}`;
      };
      const irms = (e) => (Array.isArray(e.report.i_rms) ? e.report.i_rms.reduce((a, b) => a + (num(b) ? b : 0), 0) : null);
      const rows = done.map((e) => {
        const m = e.report.measured || {};
        const p = e.report.predicted || e.predicted || {};
        const diff = num(m[index]) && num(p[index]) && p[index] !== 0 ? m[index] / p[index] - 1 : null;
        return h('tr', { dataset: { execution: e.id, springs: (e.springs || {}).set || 'optimal' } },
          h('th', { scope: 'row' }, h('a', { href: `#/executions/${encodeURIComponent(e.id)}` }, setName(e))),
          h('td', null, e.driver || ''),
          ['J1', 'J2'].map((name) => [
            numCell(m[name], fmt.sig(m[name]), `measured-${name}`),
            numCell(p[name], fmt.sig(p[name]), `predicted-${name}`)]),
          numCell(diff, diff === null ? fmt.DASH : fmt.percent(diff, 2), 'difference'),
          numCell(irms(e), fmt.sig(irms(e)), 'i-rms'));
      });
      const plot = h('div', { id: 'plot-runs', class: 'plot' });
      replaceChildren(box,
        h('div', { class: 'table-wrap' },
          h('table', { id: 'runs-table', class: 'table' },
            h('thead', null, h('tr', null, h('th', null, 'springs'), h('th', null, 'arm'),
              ['J1', 'J2'].map((name) => [h('th', { class: 'num' }, `${name} measured`, h('span', { class: 'unit' }, fmt.INDEX_UNITS[name])),
                h('th', { class: 'num' }, `${name} predicted`, h('span', { class: 'unit' }, fmt.INDEX_UNITS[name]))]),
              h('th', { class: 'num' }, `${index} measured − predicted`),
              h('th', { class: 'num' }, 'I_RMS total', h('span', { class: 'unit' }, 'A')))),
            h('tbody', null, rows))),
        plot);
      const labels = [];
      const values = [];
      const colors = [];
      for (const e of done) {
        const m = e.report.measured || {};
        const p = e.report.predicted || e.predicted || {};
        labels.push(`${setName(e)} measured`, `${setName(e)} predicted`);
        values.push(num(m[index]) ? m[index] : null, num(p[index]) ? p[index] : null);
        colors.push('#2563eb', '#93c5fd');
      }
      try {
        charts.push(barChart(plot, { labels, values, yLabel: `${index} per period`, format: (v) => fmt.sig(v), colors, height: 230 }));
      } catch (err) {
        console.error('chart failed', err);
      }
    }).catch((err) => {
      if (!alive) return;
      replaceChildren(box, errorLine(err));
    });
    return card('Runs on the arm', { class: 'runs-card' },
      muted(`Measured against predicted per spring set (${index} is the job's index): the paper's Table IV from one job.`), box);
  }

  // The task as it was submitted, to read, or to edit and submit again.
  function taskCard() {
    const pre = h('pre', { id: 'job-task', class: 'task-json mono' }, 'loading the task…');
    const edit = h('button', { id: 'edit-resubmit', type: 'button', class: 'secondary', 'data-needs': 'submit', disabled: true }, 'Edit and resubmit');
    let task = null;
    get(`${base}/task`).then((answer) => {
      if (!alive) return;
      task = answer;
      pre.textContent = JSON.stringify(answer, null, 2);
      edit.disabled = false;
    }).catch((err) => {
      if (!alive) return;
      replaceChildren(pre, errorLine(err));
    });
    edit.addEventListener('click', () => {
      if (!task) return;
      setDraft(task);
      ctx.go('#/submit');
    });
    const details = h('details', { class: 'task-details', open: job.status === 'failed' ? true : null },
      h('summary', null, 'Task document'), pre);
    return card('Task', { class: 'task-card' }, h('div', { class: 'page-tools' }, edit), details);
  }

  function executionsCard() {
    const list = Array.isArray(job.executions) ? job.executions : [];
    const items = list.map((e) => {
      const eid = typeof e === 'object' && e !== null ? e.id ?? e.execution : e;
      const info = typeof e === 'object' && e !== null
        ? [e.driver, num(e.cycles) ? `${e.cycles} cycle(s)` : null, num(e.created_ms) ? fmt.time(e.created_ms) : null].filter(Boolean).join(' · ')
        : '';
      return h('li', { dataset: { execution: String(eid) } },
        h('a', { href: `#/executions/${encodeURIComponent(eid)}`, class: 'mono' }, String(eid)),
        info ? h('span', { class: 'muted' }, ` ${info}`) : null,
        typeof e === 'object' && e && e.status ? h('span', null, ' ', statusBadge(e.status)) : null);
    });
    return card('Executions', { class: 'executions-card' },
      h('ul', { id: 'executions-list', class: 'plain-list' }, items),
      items.length ? null : muted('Not run on an arm yet.'));
  }

  // ---- the page ----

  function render() {
    destroyCharts();
    renderHeader();
    const later = [];
    const parts = [];
    if (job.status === 'failed') {
      const e = job.error || {};
      parts.push(h('div', { id: 'job-error', class: 'error-box', role: 'alert' },
        h('strong', null, e.code || 'failed'), ': ', e.message || 'the job failed',
        e.path ? h('div', { class: 'muted' }, 'field: ', h('code', null, e.path)) : null));
    }
    if (job.status === 'cancelled') parts.push(h('p', { class: 'banner' }, 'This job was cancelled.'));
    if (job.status === 'queued' || job.status === 'running') {
      parts.push(liveObjectiveCard());
    }
    const r = job.result;
    if (job.status === 'succeeded' && r) {
      parts.push(
        warningsCard(r),
        h('div', { class: 'two-col' }, springsCard(r), summaryCard(r)),
        comparisonCard(r, later),
        trajectoryCard(r, later),
        sweepCard(r, later),
        objectiveCard(r, later),
        h('div', { class: 'two-col' }, dispatchCard(r), executionsCard()),
        runsCard(r, later));
    } else if (FINAL.has(job.status) && Array.isArray(job.executions) && job.executions.length) {
      parts.push(executionsCard());
    }
    parts.push(taskCard());
    replaceChildren(body, parts);
    for (const fn of later) {
      try {
        fn();
      } catch (err) {
        console.error('chart failed', err);
      }
    }
    if (job.status === 'running' && job.progress && num(job.progress.iteration)) appendProgress(job.progress);
  }

  async function load() {
    try {
      const answer = await get(base);
      if (!alive) return;
      const changed = !job || job.status !== answer.status;
      job = answer;
      if (changed || FINAL.has(job.status)) render();
      else renderHeader();
      if (!FINAL.has(job.status)) follow();
      else stopFollowing();
    } catch (err) {
      if (!alive) return;
      setStatus('unknown');
      replaceChildren(body, errorLine(err));
      ctx.notify(err, { context: `reading job ${id}` });
      stopFollowing();
    }
  }

  function follow() {
    if (!stopStream) {
      stopStream = liveEvents(`${base}/events`, {
        onEvent: (type, data) => {
          if (type === 'progress') appendProgress(data);
          else if (type === 'state' && data && data.status && job && data.status !== job.status) {
            job.status = data.status;
            if (FINAL.has(data.status)) {
              stopFollowing();
              load();
            } else {
              render();
            }
          }
        },
        onStatus: (s) => {
          liveState.className = `live-state live-${s}`;
          liveState.textContent = s === 'live' ? '● live' : s === 'connecting' ? 'connecting…' : s === 'down' ? 'reconnecting…' : '';
        },
        onError: (err) => ctx.notify(err, { context: 'following the job' }),
        shouldReconnect: () => alive && job && !FINAL.has(job.status),
      });
    }
    if (!poll) {
      // a slow safety net should the stream be cut by a proxy
      poll = setInterval(async () => {
        try {
          const answer = await get(base);
          if (alive && job && answer.status !== job.status) load();
        } catch {
          // the stream or the next poll will say
        }
      }, 5000);
    }
  }

  function stopFollowing() {
    if (stopStream) stopStream();
    stopStream = null;
    clearInterval(poll);
    poll = null;
    liveState.textContent = '';
  }

  load();

  return () => {
    alive = false;
    stopFollowing();
    destroyCharts();
  };
}
