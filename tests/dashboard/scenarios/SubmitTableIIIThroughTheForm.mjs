// Issue 6: the paper's Table III example submitted through the form succeeds; the springs
// shown are the API's; the comparison has its six entries; every plot is drawn; the job is
// in the live list.
import {
  check, chooseExample, checkPlots, checkSprings, getJob, isDeepStrictEqual, openWithToken,
  waitHash, waitInPage, waitText, waitVisible,
} from './lib.mjs';

const FILE = 'table3_sea_j2_optimize.json';
const PLOTS = ['#plot-savings', '#plot-q', '#plot-qd', '#plot-theta', '#plot-tau', '#plot-sweep-0',
  '#plot-sweep-1', '#plot-objective'];
const LABELS = ['optimal', 'rigid', 'stiffness_min', 'stiffness_max', 'catalogue', 'sinusoid'];

export default async function (t) {
  const { page } = t;
  await openWithToken(t, t.tokens.admin, 'admin');
  await t.shot('01-jobs-with-token');

  await waitVisible(page, '#nav-submit', 'the submit link for an admin token');
  await page.click('#nav-submit');
  await waitHash(page, '^#/submit$', 'the submit page after clicking #nav-submit');
  const example = await chooseExample(t, FILE);
  await waitInPage(page, 'the form input /robot/links/1/mass to hold the example\'s 0.05',
    () => Number(document.querySelector('[data-path="/robot/links/1/mass"]')?.value) === 0.05);
  await t.shot('02-submit-form');

  const posted = page.waitForRequest((r) => r.method() === 'POST' && new URL(r.url()).pathname === '/v1/jobs',
    { timeout: 15000 }).catch(() => null);
  await waitVisible(page, '#submit-button', 'the submit button');
  await page.click('#submit-button');
  const request = await posted;
  check(request, 'clicking #submit-button sent no POST /v1/jobs within 15 s');
  let sent;
  try {
    sent = JSON.parse(request.postData());
  } catch (e) {
    check(false, `the page's POST /v1/jobs body is not JSON (${e.message}): ${request.postData()?.slice(0, 300)}`);
  }
  check(isDeepStrictEqual(sent, example),
    `the task the form sent is not ${FILE}:\nsent ${JSON.stringify(sent)}\nfile ${JSON.stringify(example)}`);

  const id = await waitHash(page, '^#/jobs/([^/]+)$', 'the job page after a successful submit');
  t.log(`job ${id}`);
  await waitText(page, '#job-status', 'succeeded', `job ${id} to succeed on its page`, 120000);
  await waitVisible(page, '#plot-objective canvas', 'the objective plot', 15000);
  await t.shot('03-job-page');

  const job = await getJob(t, id);
  check(job.status === 'succeeded', `GET /v1/jobs/${id}: status ${job.status}`);
  check(job.result?.name === example.name, `GET /v1/jobs/${id}: the result is not of ${FILE}: ${job.result?.name}`);
  await checkSprings(t, job.result, `job ${id}`);

  const apiLabels = (job.result.comparison || []).map((c) => c.label);
  for (const label of LABELS) {
    check(apiLabels.includes(label), `the API's result has no comparison entry ${label} (${apiLabels})`);
    const n = await page.locator(`#comparison-table tr[data-label="${label}"]`).count();
    check(n === 1, `#comparison-table has ${n} rows tr[data-label="${label}"], not 1`);
  }

  await checkPlots(t, PLOTS);
  await t.shot('04-job-page-plots');

  await page.click('#nav-jobs');
  await waitHash(page, '^#/jobs$', 'the job list after clicking #nav-jobs');
  await waitText(page, `#jobs-table tr[data-job-id="${id}"] .job-status`, 'succeeded', `job ${id} in the list`);
  await t.shot('05-jobs-list');
}
