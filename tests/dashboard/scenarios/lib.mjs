// Shared helpers of the dashboard's browser scenarios (tests/dashboard/scenario.mjs runs one).
//
// A scenario gets a context `t` with the daemon's URL and tokens, a Chromium page (headless,
// its own fresh profile), calls against the API from node (`t.api`), waits that fail with a
// message saying what was awaited on which page, and `t.shot(step)`, a full-page screenshot
// in ARTIFACTS named NAME-step.png. The run fails on any uncaught page error, any console
// error, any call of the page answered with an error the scenario did not expect, and any
// request that is not to loopback. Only the hooks of server/dashboard/README.md ("Test
// hooks") are used to find things in the page.
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { isDeepStrictEqual } from 'node:util';

export class ScenarioError extends Error {}

export function fail(message) {
  throw new ScenarioError(message);
}

export function check(condition, message) {
  if (!condition) fail(message);
}

function env(name) {
  const v = process.env[name];
  if (!v) fail(`environment variable ${name} is not set (tests/dashboard/dashboard_browser_test.cpp sets it)`);
  return v;
}

export function loadPlaywright() {
  const dir = env('PLAYWRIGHT_PATH');
  const require = createRequire(path.join(dir, 'noop.js'));
  try {
    return require('playwright-core');
  } catch (e) {
    fail(`cannot load playwright-core from ${dir} (${e.message}); scripts/setup.sh installs it (npm ci in server/dashboard)`);
  }
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// fetch with the bearer token; returns {status, headers, text, json}.
async function apiCall(base, method, pathname, { token, body, timeoutMs = 15000 } = {}) {
  const headers = {};
  if (token) headers.Authorization = `Bearer ${token}`;
  let payload;
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    payload = typeof body === 'string' ? body : JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(base + pathname, { method, headers, body: payload, signal: AbortSignal.timeout(timeoutMs) });
  } catch (e) {
    fail(`${method} ${pathname}: the daemon did not answer (${e.message})`);
  }
  const text = await res.text();
  let json;
  try {
    json = JSON.parse(text);
  } catch {
    json = undefined;
  }
  return { status: res.status, headers: res.headers, text, json };
}

const LOOPBACK = new Set(['127.0.0.1', 'localhost', '[::1]', '::1']);

export function isLoopback(url) {
  try {
    const u = new URL(url);
    if (u.protocol === 'data:' || u.protocol === 'blob:' || u.protocol === 'about:') return true;
    return LOOPBACK.has(u.hostname);
  } catch {
    return false;
  }
}

// The console text Chromium logs for a request answered with an error status (not a script
// error: these are judged by the responses they belong to, see `responses` below).
const NETWORK_STATUS = /^Failed to load resource: the server responded with a status of (\d{3})/;
const NETWORK_ABORTED = /^Failed to load resource: net::ERR_ABORTED/;

export async function runScenario(name, scenario) {
  const url = env('SPRINGTUNE_URL').replace(/\/$/, '');
  const artifacts = env('ARTIFACTS');
  const chromiumPath = env('CHROMIUM');
  fs.mkdirSync(artifacts, { recursive: true });
  for (const f of fs.readdirSync(artifacts)) {
    if (f.startsWith(`${name}-`) && f.endsWith('.png')) fs.rmSync(path.join(artifacts, f));
  }

  const problems = []; // page errors, console errors, unexpected error answers, foreign requests
  const started = Date.now();
  const log = (...a) => console.log(`[${name} ${((Date.now() - started) / 1000).toFixed(1)} s]`, ...a);
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'springtune-chromium-'));
  let context;
  const shots = [];
  const expectedErrors = []; // {status, method, path: RegExp, why}

  const t = {
    name,
    url,
    tokens: {
      admin: env('SPRINGTUNE_ADMIN_TOKEN'),
      read: env('SPRINGTUNE_READ_TOKEN'),
      driver: env('SPRINGTUNE_DRIVER_TOKEN'),
    },
    examples: env('SPRINGTUNE_EXAMPLES'),
    log,
    sleep,
    api: (method, pathname, opts) => apiCall(url, method, pathname, opts),
    example(file) {
      return JSON.parse(fs.readFileSync(path.join(t.examples, file), 'utf8'));
    },
    // An answer >= 400 to one of the page's calls that the scenario provokes on purpose.
    expectError(status, method, pathRe, why) {
      expectedErrors.push({ status, method, path: pathRe, why });
    },
    async shot(step, page = t.page) {
      const file = path.join(artifacts, `${name}-${step}.png`);
      const scroll = await page.evaluate(() => [scrollX, scrollY]).catch(() => [0, 0]);
      await page.screenshot({ path: file, fullPage: true, timeout: 15000 });
      // Chromium's full-page capture resizes the view for a moment and leaves the scroll
      // position the page reports out of step with where input lands (a click then hits
      // what lies ~100 px off): scroll explicitly, so both agree again, before going on.
      await page.evaluate(async ([x, y]) => {
        const frame = () => new Promise((r) => requestAnimationFrame(() => r()));
        window.scrollTo(0, 0);
        await frame();
        window.scrollTo(x, y);
        await frame();
        await frame();
      }, scroll).catch(() => {});
      shots.push(file);
      log(`screenshot ${file} (${page.url()})`);
    },
  };

  const watchdog = setTimeout(() => {
    console.error(`[${name}] FAILED: the scenario ran over 170 s`);
    process.exit(3);
  }, 170000);

  let failed = null;
  try {
    check(fs.existsSync(chromiumPath), `${chromiumPath} is missing: scripts/setup.sh installs Chromium`);
    const { chromium } = loadPlaywright();
    context = await chromium.launchPersistentContext(profile, {
      executablePath: chromiumPath,
      headless: true,
      args: [
        '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync',
      ],
      viewport: { width: 1280, height: 900 },
      timeout: 30000,
    });
    // Loopback only: anything else is refused and fails the run.
    await context.route('**/*', (route) => {
      const u = route.request().url();
      if (isLoopback(u)) return route.continue();
      problems.push(`a request left loopback: ${route.request().method()} ${u}`);
      return route.abort('blockedbyclient');
    });
    const page = context.pages()[0] ?? (await context.newPage());
    t.page = page;
    t.context = context;
    page.setDefaultTimeout(15000);
    page.on('pageerror', (e) => problems.push(`page error on ${page.url()}: ${e.stack || e.message}`));
    page.on('console', (msg) => {
      if (msg.type() !== 'error') return;
      const text = msg.text();
      if (NETWORK_STATUS.test(text) || NETWORK_ABORTED.test(text)) return; // judged by its response
      problems.push(`console error on ${page.url()}: ${text} (at ${msg.location().url}:${msg.location().lineNumber})`);
    });
    page.on('response', async (res) => {
      if (res.status() < 400) return;
      const req = res.request();
      const u = new URL(res.url());
      let auth = '';
      try {
        auth = (await req.allHeaders()).authorization || '';
      } catch {
        auth = req.headers().authorization || '';
      }
      if (res.status() === 401 && !auth) return; // the page before a token was entered
      if (res.status() === 404 && u.pathname === '/favicon.ico') return; // the browser's own request
      const ok = expectedErrors.find(
        (e) => e.status === res.status() && e.method === req.method() && e.path.test(u.pathname),
      );
      if (ok) return;
      let body = '';
      try {
        body = (await res.text()).slice(0, 300);
      } catch {
        /* a stream */
      }
      problems.push(`the page's call ${req.method()} ${u.pathname}${u.search} answered ${res.status()} ${body}`);
    });
    page.on('requestfailed', (req) => log(`request failed: ${req.method()} ${req.url()} ${req.failure()?.errorText}`));

    log(`browser started`);
    await scenario(t);
    await sleep(300); // let the last responses' handlers run
    if (problems.length) fail(`the page reported problems:\n  - ${problems.join('\n  - ')}`);
  } catch (e) {
    failed = e;
  }
  if (failed && t.page) {
    try {
      await t.shot('failure');
    } catch (e) {
      log(`no failure screenshot: ${e.message}`);
    }
  }
  try {
    if (context) await context.close();
  } catch (e) {
    log(`closing the browser: ${e.message}`);
  }
  fs.rmSync(profile, { recursive: true, force: true });
  clearTimeout(watchdog);
  if (failed) {
    log(`FAILED`);
    console.error(`[${name}] FAILED: ${failed instanceof ScenarioError ? failed.message : failed.stack}`);
    if (problems.length) console.error(`[${name}] the page also reported:\n  - ${problems.join('\n  - ')}`);
    console.error(`[${name}] screenshots: ${shots.join(', ') || 'none'}`);
    return 1;
  }
  log(`passed; screenshots: ${shots.join(', ')}`);
  return 0;
}

// ---- waiting, with messages -------------------------------------------------------------

// Text of a few hooks that say what the page shows, for a failure message.
export async function pageState(page) {
  try {
    return await page.evaluate(() => {
      const text = (sel) => {
        const el = document.querySelector(sel);
        return el ? JSON.stringify(el.textContent.trim().slice(0, 200)) : 'absent';
      };
      return `location ${location.hash || '(no hash)'}; #role ${text('#role')}; #notice ${text('#notice')}; ` +
        `#job-status ${text('#job-status')}; #job-error ${text('#job-error')}; #execution-status ${text('#execution-status')}`;
    });
  } catch (e) {
    return `(page state unavailable: ${e.message})`;
  }
}

// Waits until fn(arg) is truthy in the page; returns its value. `what` says what is awaited.
export async function waitInPage(page, what, fn, arg, timeoutMs = 15000) {
  try {
    const handle = await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 100 });
    return await handle.jsonValue();
  } catch (e) {
    if (e instanceof ScenarioError) throw e;
    fail(`timed out after ${timeoutMs / 1000} s waiting for ${what} on ${page.url()} ` +
      `(${e.message.split('\n')[0]}); the page shows: ${await pageState(page)}`);
  }
}

export async function waitVisible(page, selector, what, timeoutMs = 15000) {
  try {
    await page.locator(selector).first().waitFor({ state: 'visible', timeout: timeoutMs });
  } catch (e) {
    const count = await page.locator(selector).count().catch(() => '?');
    fail(`timed out after ${timeoutMs / 1000} s waiting for ${what} (${selector} visible; ${count} in the DOM) ` +
      `on ${page.url()}; the page shows: ${await pageState(page)}`);
  }
}

// Polls a node-side condition: fn() returns a value or undefined/false to go on.
export async function waitFor(what, fn, timeoutMs = 30000, everyMs = 100) {
  const deadline = Date.now() + timeoutMs;
  let last;
  while (Date.now() < deadline) {
    last = await fn();
    if (last && last.done) return last.value;
    await sleep(everyMs);
  }
  fail(`timed out after ${timeoutMs / 1000} s waiting for ${what}${last && last.state ? ` (last seen: ${last.state})` : ''}`);
}

// Waits until the element's trimmed text equals `expected`.
export async function waitText(page, selector, expected, what, timeoutMs = 15000) {
  await waitInPage(
    page,
    `${what} (${selector} reading ${JSON.stringify(expected)})`,
    ([sel, want]) => {
      const el = document.querySelector(sel);
      return el !== null && el.textContent.trim() === want;
    },
    [selector, expected],
    timeoutMs,
  );
}

// Waits until location.hash matches the regular expression; returns its first group.
export async function waitHash(page, source, what, timeoutMs = 15000) {
  const match = await waitInPage(
    page,
    `${what} (location.hash matching ${source})`,
    (src) => {
      const m = new RegExp(src).exec(location.hash);
      return m ? m[1] ?? m[0] : null;
    },
    source,
    timeoutMs,
  );
  return decodeURIComponent(match);
}

export async function isShown(page, selector) {
  const loc = page.locator(selector);
  if ((await loc.count()) === 0) return false;
  return loc.first().isVisible();
}

// ---- the page's common steps ------------------------------------------------------------

// Opens the dashboard and enters `token` in #token / #token-save; waits for #role to read `role`.
export async function openWithToken(t, token, role, hash = '#/jobs') {
  const { page } = t;
  try {
    await page.goto(`${t.url}/${hash}`, { waitUntil: 'load', timeout: 20000 });
  } catch (e) {
    fail(`could not load the dashboard at ${t.url}/${hash}: ${e.message.split('\n')[0]}`);
  }
  await enterToken(t, token, role);
}

export async function enterToken(t, token, role) {
  const { page } = t;
  await waitVisible(page, '#token', 'the token field');
  await page.fill('#token', token);
  await waitVisible(page, '#token-save', 'the token save button');
  await page.click('#token-save');
  await waitText(page, '#role', role, `the role of the token just saved`);
}

// Goes to a route by setting the hash (the page's own links do the same).
export async function goHash(page, hash) {
  await page.evaluate((h) => {
    location.hash = h;
  }, hash);
}

// ---- the API from node ------------------------------------------------------------------

export async function submitJob(t, task, token = t.tokens.admin) {
  const r = await t.api('POST', '/v1/jobs', { token, body: task });
  check(r.status === 202, `POST /v1/jobs answered ${r.status} ${r.text}`);
  check(typeof r.json?.id === 'string', `POST /v1/jobs gave no id: ${r.text}`);
  return r.json.id;
}

export async function waitJob(t, id, status = 'succeeded', timeoutMs = 120000) {
  return waitFor(`job ${id} to be ${status} (GET /v1/jobs/${id})`, async () => {
    const r = await t.api('GET', `/v1/jobs/${encodeURIComponent(id)}`, { token: t.tokens.admin });
    if (r.status !== 200) return { state: `${r.status} ${r.text.slice(0, 200)}` };
    const s = r.json.status;
    if (s === status) return { done: true, value: r.json };
    if (['succeeded', 'failed', 'cancelled'].includes(s)) fail(`job ${id} ended ${s}, not ${status}: ${r.text.slice(0, 500)}`);
    return { state: s };
  }, timeoutMs, 100);
}

export async function getJob(t, id, token = t.tokens.admin) {
  const r = await t.api('GET', `/v1/jobs/${encodeURIComponent(id)}`, { token });
  check(r.status === 200, `GET /v1/jobs/${id} answered ${r.status} ${r.text}`);
  return r.json;
}

export async function listJobIds(t) {
  const r = await t.api('GET', '/v1/jobs?limit=1000', { token: t.tokens.admin });
  check(r.status === 200, `GET /v1/jobs answered ${r.status} ${r.text}`);
  return r.json.jobs.map((j) => `${j.id}:${j.status}`);
}

// ---- checks shared by scenarios ---------------------------------------------------------

// Every joint of the result has a row tr[data-joint=j] whose td.spring-stiffness data-value
// is result.stiffness[j] (the same double; "rigid" for null).
export async function checkSprings(t, result, where) {
  const { page } = t;
  const stiffness = result.stiffness;
  check(Array.isArray(stiffness) && stiffness.length > 0, `the API's result has no stiffness array: ${JSON.stringify(stiffness)}`);
  await waitInPage(
    page,
    `${stiffness.length} rows of #springs-table with td.spring-stiffness[data-value] (${where})`,
    (n) => {
      for (let j = 0; j < n; ++j) {
        const cell = document.querySelector(`#springs-table tr[data-joint="${j}"] td.spring-stiffness`);
        if (!cell || !cell.hasAttribute('data-value')) return false;
      }
      return true;
    },
    stiffness.length,
  );
  const shown = await page.evaluate(() =>
    [...document.querySelectorAll('#springs-table tr[data-joint]')].map((tr) => ({
      joint: tr.getAttribute('data-joint'),
      values: [...tr.querySelectorAll('td.spring-stiffness')].map((td) => td.getAttribute('data-value')),
    })),
  );
  check(shown.length === stiffness.length,
    `#springs-table has ${shown.length} joint rows (${JSON.stringify(shown)}), the API's result ${stiffness.length} joints`);
  for (let j = 0; j < stiffness.length; ++j) {
    const row = shown.find((r) => r.joint === String(j));
    check(row, `#springs-table has no tr[data-joint="${j}"]: ${JSON.stringify(shown)}`);
    check(row.values.length === 1, `tr[data-joint="${j}"] has ${row.values.length} td.spring-stiffness`);
    const v = row.values[0];
    if (stiffness[j] === null) {
      check(v === 'rigid', `joint ${j}: the API says rigid (null), the page's data-value is ${JSON.stringify(v)}`);
    } else {
      check(v !== null && v.trim() !== '' && Number(v) === stiffness[j],
        `joint ${j}: the page's data-value ${JSON.stringify(v)} is not the API's stiffness ${stiffness[j]} (exactly)`);
    }
  }
  t.log(`springs shown = API's: ${JSON.stringify(shown.map((r) => r.values[0]))} vs ${JSON.stringify(stiffness)}`);
}

// Each plot div holds a canvas with data drawn in it, not only axes. The canvas's pixels are
// composited over the page's background behind it (as they are seen) and compared with the
// most common colour, the background. The chart's grid lines are the rows and columns of
// which >= 50 % of the pixels differ from the background (uPlot draws the grid across the
// whole plot area, and nothing else but a flat series or a bar does); the region between the
// outermost grid rows and columns lies inside the plot area, so the axes' tick labels and
// titles, drawn outside it, are not in it. "Ink" there is a pixel that differs by more than
// 48 of 255 in some channel from the background and from the grid's colour: an axes-only
// chart has none. A series drawn across the plot puts ink in most columns of the region, a
// bar chart fills areas of it; so a plot passes when >= 25 % of the region's columns hold ink
// or >= 1 % of its pixels are ink, and > 0.5 % of all its pixels differ from the background.
// (Without a grid the region is the canvas less 20 % left, 10 % right, 5 % top, 35 % bottom.)
export async function plotInk(page, selector) {
  return page.evaluate((sel) => {
    const div = document.querySelector(sel);
    if (!div) return { ok: false, why: 'the element is absent' };
    const canvases = [...div.querySelectorAll('canvas')];
    if (canvases.length === 0) return { ok: false, why: 'it holds no canvas' };
    const backdrop = (el) => {
      for (let e = el; e; e = e.parentElement) {
        const m = /rgba?\(([^)]+)\)/.exec(getComputedStyle(e).backgroundColor);
        if (m) {
          const [r, g, b, a = 1] = m[1].split(',').map(Number);
          if (a > 0) return [r, g, b];
        }
      }
      return [255, 255, 255];
    };
    const stats = [];
    for (const c of canvases) {
      const w = c.width;
      const h = c.height;
      if (w < 50 || h < 30) {
        stats.push({ w, h, why: 'too small' });
        continue;
      }
      let data;
      try {
        data = c.getContext('2d').getImageData(0, 0, w, h).data;
      } catch (e) {
        stats.push({ w, h, why: `getImageData: ${e.message}` });
        continue;
      }
      const [br, bg, bb] = backdrop(c);
      const rgb = new Int32Array(w * h * 3);
      const counts = new Map();
      for (let p = 0; p < w * h; ++p) {
        const a = data[p * 4 + 3] / 255;
        const r = Math.round(data[p * 4] * a + br * (1 - a));
        const g = Math.round(data[p * 4 + 1] * a + bg * (1 - a));
        const b = Math.round(data[p * 4 + 2] * a + bb * (1 - a));
        rgb[p * 3] = r;
        rgb[p * 3 + 1] = g;
        rgb[p * 3 + 2] = b;
        const key = (r << 16) | (g << 8) | b;
        counts.set(key, (counts.get(key) || 0) + 1);
      }
      let top = 0;
      let topCount = -1;
      for (const [k, n] of counts) {
        if (n > topCount) {
          top = k;
          topCount = n;
        }
      }
      const back = [(top >> 16) & 255, (top >> 8) & 255, top & 255];
      const dist = (p, col) => Math.max(Math.abs(rgb[p * 3] - col[0]), Math.abs(rgb[p * 3 + 1] - col[1]),
        Math.abs(rgb[p * 3 + 2] - col[2]));
      const differs = new Uint8Array(w * h);
      for (let p = 0; p < w * h; ++p) differs[p] = dist(p, back) > 8 ? 1 : 0;
      const gridRows = [];
      const gridCols = [];
      for (let y = 0; y < h; ++y) {
        let n = 0;
        for (let x = 0; x < w; ++x) n += differs[y * w + x];
        if (n >= 0.4 * w) gridRows.push(y);
      }
      for (let x = 0; x < w; ++x) {
        let n = 0;
        for (let y = 0; y < h; ++y) n += differs[y * w + x];
        if (n >= 0.4 * h) gridCols.push(x);
      }
      // The grid's colour: the commonest differing colour on the grid rows.
      const gridCounts = new Map();
      for (const y of gridRows) {
        for (let x = 0; x < w; ++x) {
          const p = y * w + x;
          if (!differs[p]) continue;
          const key = (rgb[p * 3] << 16) | (rgb[p * 3 + 1] << 8) | rgb[p * 3 + 2];
          gridCounts.set(key, (gridCounts.get(key) || 0) + 1);
        }
      }
      let gridKey = top;
      let gridN = -1;
      for (const [k, n] of gridCounts) {
        if (n > gridN) {
          gridKey = k;
          gridN = n;
        }
      }
      const grid = [(gridKey >> 16) & 255, (gridKey >> 8) & 255, gridKey & 255];
      let x0;
      let x1;
      let y0;
      let y1;
      let region;
      if (gridRows.length >= 2 && gridCols.length >= 2 && gridRows.at(-1) - gridRows[0] >= 10 &&
          gridCols.at(-1) - gridCols[0] >= 10) {
        [x0, x1, y0, y1] = [gridCols[0], gridCols.at(-1) + 1, gridRows[0], gridRows.at(-1) + 1];
        region = 'between the grid lines';
      } else {
        [x0, x1, y0, y1] = [Math.floor(w * 0.2), Math.ceil(w * 0.9), Math.floor(h * 0.05), Math.ceil(h * 0.65)];
        region = 'inner margins (no grid found)';
      }
      let ink = 0;
      let inkColumns = 0;
      for (let x = x0; x < x1; ++x) {
        let column = false;
        for (let y = y0; y < y1; ++y) {
          const p = y * w + x;
          if (dist(p, back) > 48 && dist(p, grid) > 48) {
            ++ink;
            column = true;
          }
        }
        if (column) ++inkColumns;
      }
      const differing = (w * h - topCount) / (w * h);
      const columnShare = inkColumns / (x1 - x0);
      const inkShare = ink / ((x1 - x0) * (y1 - y0));
      stats.push({
        w, h, region: `${region} x ${x0}..${x1} y ${y0}..${y1}`,
        differing: +(differing * 100).toFixed(2),
        inkColumns: +(columnShare * 100).toFixed(1),
        ink: +(inkShare * 100).toFixed(2),
        ok: differing > 0.005 && (columnShare >= 0.25 || inkShare >= 0.01),
      });
    }
    return { ok: stats.some((s) => s.ok), stats };
  }, selector);
}

export async function checkPlots(t, selectors, timeoutMs = 15000) {
  const { page } = t;
  for (const sel of selectors) {
    const deadline = Date.now() + timeoutMs;
    let r;
    for (;;) {
      r = await plotInk(page, sel);
      if (r.ok || Date.now() > deadline) break;
      await sleep(200);
    }
    check(r.ok, `the plot ${sel} on ${page.url()} has no data drawn after ${timeoutMs / 1000} s: ` +
      `${r.why || ''} ${JSON.stringify(r.stats || [])} (percentages: pixels differing from the background; ` +
      `columns of the plot region with ink; ink pixels of the plot region)`);
    t.log(`plot ${sel}: ${JSON.stringify(r.stats)}`);
  }
}

// Pointer-get on a JSON document.
export function pointerGet(doc, pointer) {
  let v = doc;
  for (const raw of pointer.split('/').slice(1)) {
    const k = raw.replace(/~1/g, '/').replace(/~0/g, '~');
    if (v === null || typeof v !== 'object' || !(k in v)) return undefined;
    v = v[k];
  }
  return v;
}

export function pointerSet(doc, pointer, value) {
  const keys = pointer.split('/').slice(1).map((k) => k.replace(/~1/g, '/').replace(/~0/g, '~'));
  let v = doc;
  for (const k of keys.slice(0, -1)) v = v[k];
  v[keys[keys.length - 1]] = value;
  return doc;
}

export { isDeepStrictEqual };

// Submit page: chooses the example in #example-select and waits until the editor holds it.
export async function chooseExample(t, file) {
  const { page } = t;
  const example = t.example(file);
  await waitVisible(page, '#example-select', 'the example chooser on the submit page');
  await waitInPage(page, `an option ${file} in #example-select`,
    (f) => [...(document.querySelector('#example-select')?.options || [])].some((o) => o.value === f), file);
  await page.selectOption('#example-select', file);
  await waitInPage(page, `#task-json to hold ${file} after choosing it`, (want) => {
    try {
      return JSON.parse(document.querySelector('#task-json').value).name === want;
    } catch {
      return false;
    }
  }, example.name);
  return example;
}
