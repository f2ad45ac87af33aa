// format.js: how numbers read on the page: stiffness (4 significant figures, N·m/rad, null =
// rigid), savings as percentages, the indices with their units, times and durations.

export const INDEX_UNITS = { J1: 'W²·s', J2: 'N²·m²·s', JT: 'J' };
export const DASH = '—';

/** A number to `sig` significant figures; fixed notation from 1e-3 to 1e4, else a×10^b. */
export function sig(x, digits = 4) {
  if (x === null || x === undefined || typeof x !== 'number' || !Number.isFinite(x)) return DASH;
  if (x === 0) return '0';
  const r = Number(x.toPrecision(digits));
  const a = Math.abs(r);
  if (a >= 1e-3 && a < 1e4) {
    const exponent = Math.floor(Math.log10(a));
    const decimals = Math.max(0, digits - 1 - exponent);
    return r.toFixed(Math.min(decimals, 20)).replace('-', '−');
  }
  const [mantissa, exponent] = x.toExponential(digits - 1).split('e');
  return `${mantissa}e${Number(exponent)}`.replace('-', '−');
}

/** A stiffness: "0.01672 N·m/rad"; null (K → ∞) is "rigid". */
export function stiffness(k, { unit = true } = {}) {
  if (k === null) return 'rigid';
  if (k === undefined || typeof k !== 'number') return DASH;
  return unit ? `${sig(k)} N·m/rad` : sig(k);
}

/** A preload (rest angle) in rad. */
export function preload(q) {
  if (q === null || q === undefined || typeof q !== 'number') return DASH;
  return `${sig(q)} rad`;
}

/** A share as a percentage: 0.7094 -> "70.9 %". */
export function percent(x, decimals = 1) {
  if (x === null || x === undefined || typeof x !== 'number' || !Number.isFinite(x)) return DASH;
  const p = x * 100;
  const text = Math.abs(p) >= 1000 ? Math.round(p).toLocaleString('en-US') : p.toFixed(decimals);
  return `${text.replace('-', '−')} %`;
}

/** An index value with its unit: "1.154e−4 N²·m²·s". */
export function indexValue(value, name) {
  if (value === null || value === undefined) return DASH;
  return INDEX_UNITS[name] ? `${sig(value)} ${INDEX_UNITS[name]}` : sig(value);
}

/** The raw API number of a cell's data-value: exactly the parsed JSON number, "rigid" for null. */
export function rawValue(x) {
  if (x === null) return 'rigid';
  if (x === undefined) return '';
  return String(x);
}

/** Unix ms to a local date and time. */
export function time(ms) {
  if (typeof ms !== 'number') return DASH;
  const d = new Date(ms);
  const pad = (n) => String(n).padStart(2, '0');
  return `${d.getFullYear()}-${pad(d.getMonth() + 1)}-${pad(d.getDate())} ${pad(d.getHours())}:${pad(d.getMinutes())}:${pad(d.getSeconds())}`;
}

/** A duration in ms: "84 ms", "2.3 s", "4 min 12 s". */
export function duration(ms) {
  if (typeof ms !== 'number' || !Number.isFinite(ms)) return DASH;
  if (ms < 1000) return `${Math.round(ms)} ms`;
  if (ms < 60000) return `${(ms / 1000).toFixed(1)} s`;
  const s = Math.round(ms / 1000);
  return `${Math.floor(s / 60)} min ${s % 60} s`;
}

/** "3 s ago", "5 min ago" for a Unix ms time. */
export function ago(ms) {
  if (typeof ms !== 'number') return DASH;
  const s = Math.max(0, Math.round((Date.now() - ms) / 1000));
  if (s < 60) return `${s} s ago`;
  if (s < 3600) return `${Math.floor(s / 60)} min ago`;
  if (s < 86400) return `${Math.floor(s / 3600)} h ago`;
  return time(ms);
}

/** Shortens a job id for display (full id in the title). */
export function shortId(id) {
  const s = String(id);
  return s.length > 12 ? `${s.slice(0, 8)}…` : s;
}
