// Issue 6: a succeeded job dispatched from its page to a connected sim arm (started by the
// test as sim1) shows the execution's report, measured against predicted, as the API has it,
// and its telemetry plots.
import {
  check, checkPlots, fail, goHash, openWithToken, submitJob, waitFor, waitHash, waitInPage, waitJob,
  waitText, waitVisible,
} from './lib.mjs';

const FILE = 'table3_sea_j2_optimize.json';
const ARM = 'sim1';

// The number a cell shows, and how many decimals of it are shown (for "agrees with").
// (U+2212, the typographic minus, reads as '-'; "1.154e−4", "1.154×10^−4" as 1.154e-4.)
function shownNumber(text) {
  const plain = text.replace(/\u2212/g, '-').replace(/\s*[×x]\s*10\^?/, 'e');
  const m = /[-+]?(\d+(?:\.(\d*))?|\.(\d+))(?:[eE]([-+]?\d+))?/.exec(plain);
  if (!m) return null;
  const value = Number(m[0]);
  const decimals = (m[2] ?? m[3] ?? '').length;
  const exponent = m[4] ? Number(m[4]) : 0;
  return { value, half: 0.5 * 10 ** (exponent - decimals) };
}

function agrees(text, actual) {
  const s = shownNumber(text);
  if (!s) return false;
  return Math.abs(s.value - actual) <= s.half * (1 + 1e-9) + 1e-15 * Math.abs(actual);
}

export default async function (t) {
  const { page } = t;
  await waitFor(`the sim arm ${ARM} to be listed by GET /v1/drivers`, async () => {
    const r = await t.api('GET', '/v1/drivers', { token: t.tokens.admin });
    if (r.status !== 200) return { state: `${r.status} ${r.text}` };
    return { done: r.json.some((d) => d.name === ARM), state: JSON.stringify(r.json.map((d) => d.name)) };
  }, 30000);
  const id = await submitJob(t, t.example(FILE));
  await waitJob(t, id);
  t.log(`job ${id} succeeded`);

  await openWithToken(t, t.tokens.admin, 'admin');
  await page.click('#nav-drivers');
  await waitHash(page, '^#/drivers$', 'the drivers page after clicking #nav-drivers');
  await waitVisible(page, `#drivers-table tr[data-driver="${ARM}"]`, `the row of ${ARM} on the drivers page`);
  const state = (await page.locator(`#drivers-table tr[data-driver="${ARM}"] .driver-state`).textContent())?.trim();
  check(state === 'idle', `${ARM}'s .driver-state reads ${JSON.stringify(state)}, not idle`);
  await t.shot('01-drivers');

  await goHash(page, `#/jobs/${id}`);
  await waitText(page, '#job-status', 'succeeded', `job ${id} on its page`);
  await waitVisible(page, '#dispatch-driver', 'the driver chooser of a succeeded job');
  await waitInPage(page, `${ARM} among the options of #dispatch-driver`,
    (arm) => [...document.querySelector('#dispatch-driver').options].some((o) => o.value === arm), ARM);
  await page.selectOption('#dispatch-driver', ARM);
  await page.fill('#dispatch-cycles', '2');
  await t.shot('02-job-dispatch');
  const sent = page.waitForResponse((r) => r.request().method() === 'POST' &&
    new URL(r.url()).pathname === `/v1/jobs/${id}/dispatch`, { timeout: 15000 }).catch(() => null);
  await page.click('#dispatch-button');
  const response = await sent;
  check(response, `clicking #dispatch-button sent no POST /v1/jobs/${id}/dispatch within 15 s`);
  check(response.status() === 202, `the page's dispatch answered ${response.status()}: ${await response.text()}`);

  const eid = await waitHash(page, '^#/executions/([^/]+)$', 'the execution page after dispatch');
  check(eid === (await response.json()).execution, `the page went to #/executions/${eid}, the dispatch answered ${await response.text()}`);
  await waitText(page, '#execution-status', 'completed', `execution ${eid} to complete`, 120000);

  const r = await t.api('GET', `/v1/executions/${encodeURIComponent(eid)}`, { token: t.tokens.admin });
  check(r.status === 200, `GET /v1/executions/${eid} answered ${r.status} ${r.text}`);
  const e = r.json;
  check(e.status === 'completed' && e.report, `GET /v1/executions/${eid}: ${r.text.slice(0, 500)}`);
  check(e.driver === ARM && e.job === id, `execution ${eid} is of ${e.job} on ${e.driver}, not ${id} on ${ARM}`);
  check(e.cycles === 2 && e.report.cycles === 2, `execution ${eid} ran ${e.cycles} (report ${e.report.cycles}) cycles, #dispatch-cycles said 2`);

  await waitInPage(page, 'report rows J1, J2, JT with td.measured and td.predicted', () =>
    ['J1', 'J2', 'JT'].every((m) => document.querySelector(`#report-table tr[data-metric="${m}"] td.measured`) &&
      document.querySelector(`#report-table tr[data-metric="${m}"] td.predicted`)));
  const cells = await page.evaluate(() => Object.fromEntries(['J1', 'J2', 'JT'].map((m) => [m, {
    measured: document.querySelector(`#report-table tr[data-metric="${m}"] td.measured`).textContent.trim(),
    predicted: document.querySelector(`#report-table tr[data-metric="${m}"] td.predicted`).textContent.trim(),
  }])));
  t.log(`report shown ${JSON.stringify(cells)}; API ${JSON.stringify({ measured: e.report.measured, predicted: e.report.predicted })}`);
  for (const m of ['J1', 'J2', 'JT']) {
    for (const kind of ['measured', 'predicted']) {
      check(shownNumber(cells[m][kind]), `${m} td.${kind} shows no number: ${JSON.stringify(cells[m][kind])}`);
    }
  }
  // J2 is the index the task optimised.
  for (const kind of ['measured', 'predicted']) {
    const actual = e.report[kind].J2;
    if (!agrees(cells.J2[kind], actual)) {
      fail(`J2 td.${kind} reads ${JSON.stringify(cells.J2[kind])}; GET /v1/executions/${eid} says ${actual}`);
    }
  }
  await checkPlots(t, ['#plot-telemetry-q', '#plot-telemetry-current'], 20000);
  await t.shot('03-execution');
}
