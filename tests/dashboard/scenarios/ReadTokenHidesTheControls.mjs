// Issue 6: a read token sees no submit, cancel or dispatch control (and the server refuses
// those calls with 403), but still the springs; an admin token then sees the controls.
import {
  check, checkSprings, enterToken, getJob, goHash, isShown, openWithToken, submitJob, waitHash,
  waitInPage, waitJob, waitText, waitVisible,
} from './lib.mjs';

const FILE = 'table3_sea_j2_optimize.json';

async function hiddenSubmitControls(page) {
  return page.evaluate(() => [...document.querySelectorAll('[data-needs="submit"]')].map((el) => ({
    id: el.id || el.tagName.toLowerCase(),
    hiddenAttr: el.hidden,
    shown: !!(el.offsetWidth || el.offsetHeight || el.getClientRects().length) &&
      getComputedStyle(el).visibility !== 'hidden',
  })));
}

export default async function (t) {
  const { page } = t;
  const id = await submitJob(t, t.example(FILE));
  const job = await waitJob(t, id);
  t.log(`job ${id} succeeded`);

  // The server refuses the read token's writes whatever the page shows.
  const post = await t.api('POST', '/v1/jobs', { token: t.tokens.read, body: t.example(FILE) });
  check(post.status === 403, `POST /v1/jobs with the read token answered ${post.status}, not 403: ${post.text}`);
  const del = await t.api('DELETE', `/v1/jobs/${id}`, { token: t.tokens.read });
  check(del.status === 403, `DELETE /v1/jobs/${id} with the read token answered ${del.status}, not 403: ${del.text}`);
  const dispatch = await t.api('POST', `/v1/jobs/${id}/dispatch`, { token: t.tokens.read, body: { driver: 'none', cycles: 1 } });
  check(dispatch.status === 403, `POST /v1/jobs/${id}/dispatch with the read token answered ${dispatch.status}, not 403: ${dispatch.text}`);
  const get = await t.api('GET', `/v1/jobs/${id}`, { token: t.tokens.read });
  check(get.status === 200, `GET /v1/jobs/${id} with the read token answered ${get.status}: ${get.text}`);

  await openWithToken(t, t.tokens.read, 'read');
  await waitInPage(page, 'the job list to show the job', (j) => !!document.querySelector(`#jobs-table tr[data-job-id="${j}"]`), id);
  check(!(await isShown(page, '#nav-submit')), '#nav-submit is shown to a read token');
  check((await page.locator('#nav-submit').count()) === 1, '#nav-submit is not in the page');
  await t.shot('01-jobs-read');

  await goHash(page, `#/jobs/${id}`);
  await waitHash(page, '^#/jobs/([^/]+)$', 'the job page');
  await waitText(page, '#job-status', 'succeeded', `job ${id} on its page (read token)`);
  await checkSprings(t, job.result, 'read token');
  await page.waitForTimeout(500); // let the page settle its controls
  const controls = await hiddenSubmitControls(page);
  t.log(`read token, submit controls: ${JSON.stringify(controls)}`);
  check(controls.length >= 1, 'no [data-needs="submit"] element in the page at all');
  for (const c of controls) check(!c.shown, `a read token sees the submit control ${c.id}: ${JSON.stringify(c)}`);
  check(!(await isShown(page, '#dispatch-button')), '#dispatch-button is shown to a read token');
  check(!(await isShown(page, '#cancel-button')), '#cancel-button is shown to a read token');
  await t.shot('02-job-read');

  // The same page with the admin token: now the controls are there.
  await enterToken(t, t.tokens.admin, 'admin');
  await waitVisible(page, '#nav-submit', 'the submit link once the admin token is saved');
  await waitText(page, '#job-status', 'succeeded', `job ${id} on its page (admin token)`);
  await waitVisible(page, '#dispatch-button', 'the dispatch button of a succeeded job for an admin token');
  const dispatchButton = await page.evaluate(() => document.querySelector('#dispatch-button').getAttribute('data-needs'));
  check(dispatchButton === 'submit', `#dispatch-button carries data-needs=${JSON.stringify(dispatchButton)}, not "submit"`);
  await checkSprings(t, (await getJob(t, id)).result, 'admin token');
  await t.shot('03-job-admin');
}
