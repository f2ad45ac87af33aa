// Issue 6: the job list follows the daemon live: a job submitted elsewhere (from node, through
// the API) appears on an open #/jobs page and reaches succeeded there without a reload.
import { check, openWithToken, submitJob, waitInPage, waitVisible } from './lib.mjs';

const FILE = 'table3_sea_j2_optimize.json';

export default async function (t) {
  const { page } = t;
  await openWithToken(t, t.tokens.admin, 'admin', '#/jobs');
  await waitVisible(page, '#jobs-table', 'the job list');
  await page.waitForTimeout(500); // the live stream is opened
  const marker = `live-${Date.now()}`;
  await page.evaluate((m) => {
    window.__springtuneMarker = m;
  }, marker);
  let loads = 0;
  page.on('load', () => ++loads);
  page.on('domcontentloaded', () => ++loads);
  await t.shot('01-jobs-empty');

  const id = await submitJob(t, t.example(FILE));
  t.log(`job ${id} submitted from node`);
  await waitInPage(page, `the row of job ${id} (submitted through the API) to appear in #jobs-table`,
    (j) => !!document.querySelector(`#jobs-table tr[data-job-id="${j}"]`), id, 20000);
  await waitInPage(page, `the row of job ${id} to read succeeded in .job-status`, (j) => {
    const cell = document.querySelector(`#jobs-table tr[data-job-id="${j}"] .job-status`);
    return cell !== null && cell.textContent.trim() === 'succeeded';
  }, id, 60000);
  await waitInPage(page, `the row of job ${id} to show its index J2 in .job-index`, (j) => {
    const cell = document.querySelector(`#jobs-table tr[data-job-id="${j}"] .job-index`);
    return cell !== null && cell.textContent.trim() === 'J2';
  }, id, 15000);

  const after = await page.evaluate(() => ({ marker: window.__springtuneMarker, hash: location.hash }));
  check(after.marker === marker, `the page was reloaded: the window marker is ${JSON.stringify(after.marker)}`);
  check(loads === 0, `the page fired ${loads} load events while waiting`);
  check(after.hash === '#/jobs', `the page left #/jobs for ${after.hash}`);
  await t.shot('02-jobs-live');
}
