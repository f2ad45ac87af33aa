// plots.js: the uPlot charts of the dashboard. Each helper draws into a container div, sizes the
// chart to the container's width (and follows it), and returns {u, setData, destroy}:
// per-joint line plots, the log-K sweep with its optimum as a point series, bar charts (uPlot's
// bars path builder), and the solver objective that grows live while a job runs.

import uPlot from './vendor/uPlot.esm.js';
import { sig } from './format.js';

export const COLORS = ['#2563eb', '#dc2626', '#059669', '#d97706', '#7c3aed', '#0891b2', '#db2777', '#65a30d'];
export const colorOf = (j) => COLORS[j % COLORS.length];

const AXIS = { stroke: '#475569', grid: { stroke: '#e2e8f0', width: 1 }, ticks: { stroke: '#cbd5e1', width: 1 } };
const FONT = '12px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';

/** A tick or legend number: short, 3 significant figures, exponent for very small/large. */
export function tick(v) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e-3 && a < 1e5) return String(Number(v.toPrecision(3)));
  return sig(v, 2);
}

const ticks = (u, splits) => splits.map(tick);

function axis(label, extra) {
  return { ...AXIS, font: FONT, labelFont: `600 ${FONT}`, label, values: ticks, ...extra };
}

function widthOf(el) {
  const w = el.clientWidth || (el.parentElement && el.parentElement.clientWidth) || 600;
  return Math.max(240, Math.floor(w));
}

/** Makes a chart in `el` (emptied) and keeps it as wide as `el`. */
export function makeChart(el, opts, data) {
  el.textContent = '';
  el.classList.add('chart');
  const u = new uPlot({ height: 240, ...opts, width: widthOf(el) }, data, el);
  let frame = 0;
  const ro = new ResizeObserver(() => {
    cancelAnimationFrame(frame);
    frame = requestAnimationFrame(() => {
      const w = widthOf(el);
      if (Math.abs(w - u.width) > 1) u.setSize({ width: w, height: u.height });
    });
  });
  ro.observe(el);
  return {
    u,
    setData: (d) => u.setData(d),
    destroy() {
      cancelAnimationFrame(frame);
      ro.disconnect();
      u.destroy();
    },
  };
}

/** True when the values span enough decades, all positive, for a log axis to read better. */
function wantsLog(arrays, ratio = 30) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const a of arrays) {
    for (const v of a) {
      if (v === null || v === undefined || !Number.isFinite(v)) continue;
      if (v <= 0) return false;
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
  }
  return lo < Infinity && hi / lo > ratio;
}

/**
 * One series per joint against a common x: `ys[j][k]`. `extra` adds dashed series (e.g. θ next
 * to q): [{name, ys}]. Options: xLabel, yLabel, names (per joint), sync (cursor sync key).
 */
export function jointLines(el, { x, ys, xLabel, yLabel, name = (j) => `joint ${j + 1}`, extra = [], sync, height }) {
  const series = [{ label: xLabel, value: (u, v) => tick(v) }];
  const data = [x];
  ys.forEach((y, j) => {
    series.push({ label: name(j), stroke: colorOf(j), width: 1.75, value: (u, v) => tick(v) });
    data.push(y);
  });
  for (const group of extra) {
    group.ys.forEach((y, j) => {
      series.push({ label: group.name(j), stroke: colorOf(j), width: 1.25, dash: [6, 4], value: (u, v) => tick(v) });
      data.push(y);
    });
  }
  return makeChart(el, {
    height,
    scales: { x: { time: false } },
    axes: [axis(xLabel), axis(yLabel, { size: 60 })],
    series,
    cursor: sync ? { sync: { key: sync } } : {},
    legend: { live: true },
  }, data);
}

/**
 * The index of one joint against its stiffness on a log K axis, the optimum marked as a point
 * series. `kOpt` null = rigid: the mark sits at the right end of the sweep.
 */
export function sweepChart(el, { stiffness, values, indexName, unit, kOpt, jOpt, height }) {
  const xs = [];
  const ys = [];
  stiffness.forEach((k, i) => {
    const v = values[i];
    if (typeof k === 'number' && k > 0 && typeof v === 'number' && Number.isFinite(v)) {
      xs.push(k);
      ys.push(v);
    }
  });
  const marks = xs.map(() => null);
  const haveOpt = typeof jOpt === 'number' && Number.isFinite(jOpt);
  if (haveOpt && typeof kOpt === 'number' && kOpt > 0) {
    let at = xs.findIndex((k) => k >= kOpt);
    if (at < 0) at = xs.length;
    if (xs[at] === kOpt) {
      marks[at] = jOpt;
    } else {
      xs.splice(at, 0, kOpt);
      ys.splice(at, 0, jOpt);
      marks.splice(at, 0, jOpt);
    }
  } else if (haveOpt && kOpt === null && xs.length) {
    marks[xs.length - 1] = jOpt;
  }
  const logY = wantsLog([ys]);
  return makeChart(el, {
    height,
    scales: { x: { time: false, distr: 3, log: 10 }, y: logY ? { distr: 3, log: 10 } : {} },
    axes: [axis('K [N·m/rad]'), axis(`${indexName}${unit ? ` [${unit}]` : ''}`, { size: 64 })],
    series: [
      { label: 'K', value: (u, v) => tick(v) },
      { label: indexName, stroke: '#2563eb', width: 1.75, value: (u, v) => tick(v), spanGaps: true },
      {
        label: kOpt === null ? 'optimum (rigid)' : 'optimum',
        stroke: '#dc2626',
        fill: '#dc2626',
        width: 2,
        paths: () => null,
        points: { show: true, size: 11, width: 2, stroke: '#dc2626', fill: '#fff' },
        value: (u, v) => tick(v),
      },
    ],
    legend: { live: true },
  }, [xs, ys, marks]);
}

/**
 * A bar chart, one bar per label, with uPlot's bars path builder. Values beyond `clamp`
 * ([lo, hi]) are drawn cut at the edge; every bar carries its value as text.
 */
export function barChart(el, { labels, values, yLabel, format = tick, colors, clamp, height }) {
  const xs = labels.map((_, i) => i);
  const [lo, hi] = clamp || [-Infinity, Infinity];
  const drawn = values.map((v) => (v === null || v === undefined ? null : Math.min(hi, Math.max(lo, v))));
  const fills = values.map((v, i) => (colors ? colors[i] : (v !== null && v < 0 ? '#f87171' : '#60a5fa')));
  let ymin = Math.min(0, ...drawn.filter((v) => v !== null));
  let ymax = Math.max(0, ...drawn.filter((v) => v !== null));
  if (ymax === ymin) ymax = ymin + 1;
  const pad = (ymax - ymin) * 0.12;
  ymax += ymax > 0 ? pad : 0;
  ymin -= ymin < 0 ? pad : 0;

  const labelHook = (u) => {
    const { ctx } = u;
    ctx.save();
    ctx.font = `600 ${Math.round(11 * uPlot.pxRatio)}px system-ui, sans-serif`;
    ctx.fillStyle = '#0f172a';
    ctx.textAlign = 'center';
    values.forEach((v, i) => {
      if (v === null || v === undefined) return;
      const x = u.valToPos(i, 'x', true);
      const y = u.valToPos(drawn[i], 'y', true);
      const up = drawn[i] >= 0;
      ctx.textBaseline = up ? 'bottom' : 'top';
      ctx.fillText(format(v), x, y + (up ? -4 : 4) * uPlot.pxRatio);
    });
    ctx.restore();
  };

  return makeChart(el, {
    height,
    scales: { x: { time: false, range: [-0.5, labels.length - 0.5] }, y: { range: [ymin, ymax] } },
    axes: [
      axis(null, { splits: () => xs, values: (u, splits) => splits.map((i) => labels[i] ?? ''), grid: { show: false } }),
      axis(yLabel, { size: 60 }),
    ],
    series: [
      { label: 'entry', value: (u, i) => (i === null ? '' : labels[i] ?? '') },
      {
        label: yLabel,
        width: 0,
        fill: '#60a5fa',
        fillTo: () => 0,
        paths: uPlot.paths.bars({ size: [0.6, 90], disp: { fill: { unit: 3, values: () => fills } } }),
        points: { show: false },
        value: (u, v, si, i) => (i === null || i === undefined ? '' : format(values[i])),
      },
    ],
    cursor: { points: { show: false }, drag: { x: false, y: false } },
    legend: { live: true },
    hooks: { draw: [labelHook] },
  }, [xs, drawn]);
}

/**
 * The solver's objective by iteration (log axis while it stays positive) with the
 * infeasibility on a second axis; faint lines where the harmonic count changes.
 * `append(point)` adds a progress event (drawn at the next frame).
 */
export function objectiveChart(el, history, { height } = {}) {
  const h = {
    iteration: [...(history.iteration || [])],
    objective: [...(history.objective || [])],
    infeasibility: [...(history.infeasibility || [])],
    harmonics: [...(history.harmonics || [])],
  };
  let chart = null;
  let logY = true;
  let frame = 0;

  const harmonicHook = (u) => {
    const { ctx } = u;
    ctx.save();
    ctx.strokeStyle = '#94a3b8';
    ctx.fillStyle = '#64748b';
    ctx.setLineDash([3, 3]);
    ctx.lineWidth = uPlot.pxRatio;
    ctx.font = `${Math.round(10 * uPlot.pxRatio)}px system-ui, sans-serif`;
    ctx.textBaseline = 'top';
    // the first point of each harmonic count; counts that start at the same iteration as the
    // next one (tried and left at once) are not labelled
    const starts = [];
    for (let i = 0; i < h.harmonics.length; ++i) if (i === 0 || h.harmonics[i] !== h.harmonics[i - 1]) starts.push(i);
    for (let s = 0; s < starts.length; ++s) {
      const i = starts[s];
      if (s + 1 < starts.length && h.iteration[starts[s + 1]] === h.iteration[i]) continue;
      const x = u.valToPos(h.iteration[i], 'x', true);
      if (i > 0) {
        ctx.beginPath();
        ctx.moveTo(x, u.bbox.top);
        ctx.lineTo(x, u.bbox.top + u.bbox.height);
        ctx.stroke();
      }
      ctx.fillText(`h=${h.harmonics[i]}`, x + 3 * uPlot.pxRatio, u.bbox.top + 2 * uPlot.pxRatio);
    }
    ctx.restore();
  };

  const build = () => {
    if (chart) chart.destroy();
    chart = makeChart(el, {
      height,
      scales: {
        x: { time: false },
        y: logY ? { distr: 3, log: 10 } : {},
        inf: { range: (u, min, max) => [0, max > 0 ? max * 1.15 : 1] },
      },
      axes: [
        axis('iteration', { incrs: [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 20000, 50000, 100000] }),
        axis('objective', { size: 64 }),
        axis('infeasibility', { scale: 'inf', side: 1, size: 60, grid: { show: false } }),
      ],
      series: [
        { label: 'iteration' },
        { label: 'objective', stroke: '#2563eb', width: 1.75, value: (u, v) => tick(v), points: { size: 4 } },
        { label: 'infeasibility', scale: 'inf', stroke: '#d97706', width: 1.25, dash: [5, 4], value: (u, v) => tick(v), points: { show: false } },
      ],
      hooks: { draw: [harmonicHook] },
      legend: { live: true },
    }, [h.iteration, h.objective, h.infeasibility]);
  };

  logY = h.objective.length > 0 && wantsLog([h.objective], 10);
  build();

  return {
    get u() {
      return chart.u;
    },
    append(p) {
      h.iteration.push(p.iteration);
      h.objective.push(p.objective);
      h.infeasibility.push(p.infeasibility);
      h.harmonics.push(p.harmonics);
      cancelAnimationFrame(frame);
      frame = requestAnimationFrame(() => chart.setData([h.iteration, h.objective, h.infeasibility]));
    },
    count: () => h.iteration.length,
    destroy() {
      cancelAnimationFrame(frame);
      chart.destroy();
    },
  };
}
