// Issue 15: the job page's "Runs on the arm". A succeeded job is dispatched from its page with
// the optimal springs and again with "rigid" (chosen in #dispatch-springs); the job page then
// compares measured and predicted J per spring set as the API has them (#runs-table, one row per
// set, and the #plot-runs bar chart). The dispatch chooser offers only arms of the job's joint
// count (a 3-joint job is not offered the 2-joint sim1), and the task card's "Edit and
// resubmit" opens the submit page with the job's task in the editor.
import {
  check, checkPlots, goHash, openWithToken, submitJob, waitFor, waitHash, waitInPage, waitJob,
  waitText, waitVisible,
} from './lib.mjs';

const FILE = 'table3_sea_j2_optimize.json';
const ARM = 'sim1';

async function dispatchFromPage(t, id, springs) {
  const { page } = t;
  await goHash(page, `#/jobs/${id}`);
  await waitText(page, '#job-status', 'succeeded', `job ${id} on its page`);
  await waitInPage(page, `${ARM} among the options of #dispatch-driver`,
    (arm) => [...document.querySelector('#dispatch-driver').options].some((o) => o.value === arm), ARM);
  await page.selectOption('#dispatch-driver', ARM);
  await page.selectOption('#dispatch-springs', springs);
  const sent = page.waitForResponse((r) => r.request().method() === 'POST' &&
    new URL(r.url()).pathname === `/v1/jobs/${id}/dispatch`, { timeout: 15000 }).catch(() => null);
  await page.click('#dispatch-button');
  const response = await sent;
  check(response, `clicking #dispatch-button sent no POST /v1/jobs/${id}/dispatch`);
  const body = JSON.parse(response.request().postData() || '{}');
  check(springs === 'optimal' ? body.springs === undefined : body.springs === springs,
    `the dispatch with #dispatch-springs = ${springs} sent ${JSON.stringify(body)}`);
  check(response.status() === 202, `the dispatch answered ${response.status()}: ${await response.text()}`);
  const eid = await waitHash(page, '^#/executions/([^/]+)$', 'the execution page after dispatch');
  await waitText(page, '#execution-status', 'completed', `execution ${eid} to complete`, 120000);
  return eid;
}

export default async function (t) {
  const { page } = t;
  await waitFor(`the sim arm ${ARM} to be listed`, async () => {
    const r = await t.api('GET', '/v1/drivers', { token: t.tokens.admin });
    return { done: r.status === 200 && r.json.some((d) => d.name === ARM), state: r.text.slice(0, 200) };
  }, 30000);
  const task = t.example(FILE);
  const id = await submitJob(t, task);
  await waitJob(t, id);
  await openWithToken(t, t.tokens.admin, 'admin');

  const optimal = await dispatchFromPage(t, id, 'optimal');
  const rigid = await dispatchFromPage(t, id, 'rigid');
  t.log(`executions: optimal ${optimal}, rigid ${rigid}`);

  await goHash(page, `#/jobs/${id}`);
  await waitVisible(page, '#runs-table', 'the runs-on-the-arm table');
  const r = await t.api('GET', `/v1/jobs/${encodeURIComponent(id)}/executions`, { token: t.tokens.admin });
  check(r.status === 200 && r.json.executions.length === 2, `GET executions: ${r.status} ${r.text.slice(0, 300)}`);
  for (const e of r.json.executions) {
    const set = e.springs.set;
    const row = `#runs-table tr[data-execution="${e.id}"]`;
    await waitVisible(page, row, `the row of execution ${e.id} (${set})`);
    check(await page.getAttribute(row, 'data-springs') === set, `${row} is not marked ${set}`);
    for (const [cls, value] of [['measured-J2', e.report.measured.J2], ['predicted-J2', e.report.predicted.J2]]) {
      const shown = Number(await page.getAttribute(`${row} td.${cls}`, 'data-value'));
      check(Math.abs(shown - value) <= 1e-12 * Math.abs(value),
        `${row} td.${cls} holds ${shown}, GET /v1/jobs/${id}/executions says ${value}`);
    }
  }
  const sets = r.json.executions.map((e) => e.springs.set).sort();
  check(JSON.stringify(sets) === JSON.stringify(['optimal', 'rigid']), `the executions ran ${sets}`);
  await checkPlots(t, ['#plot-runs'], 20000);
  await t.shot('01-runs-on-the-arm');

  // The task as submitted, and "Edit and resubmit".
  await waitInPage(page, 'the task document in #job-task', () =>
    document.querySelector('#job-task') && document.querySelector('#job-task').textContent.trim().startsWith('{'));
  const shown = JSON.parse(await page.textContent('#job-task'));
  check(JSON.stringify(shown) === JSON.stringify(task), 'the task card differs from the submitted task');
  await page.click('#edit-resubmit');
  await waitHash(page, '^#/submit$', 'the submit page after "Edit and resubmit"');
  await waitInPage(page, 'the job\'s task in #task-json', (name) => {
    try {
      return JSON.parse(document.querySelector('#task-json').value).name === name;
    } catch {
      return false;
    }
  }, task.name);
  await t.shot('02-edit-and-resubmit');

  // A 3-joint job: the 2-joint sim1 is not offered.
  const three = {
    robot: { plane: 'horizontal', links: [0, 1, 2].map(() => ({ length: 0.1, mass: 0.2, com: 0.05, inertia: 1e-4, damping: 0.01 })) },
    actuator: { type: 'sea', joints: [0, 1, 2].map(() => ({ motor_inertia: 0.01, stiffness: { min: 0.05, max: 0.82 } })) },
    index: 'J2',
    trajectory: { fourier: { period: 1.5, joints: [0, 1, 2].map(() => ({ offset: 0.2, cos: [0.3], sin: [0] })) } },
    output: { samples: 64 },
  };
  const threeId = await submitJob(t, three);
  await waitJob(t, threeId);
  await goHash(page, `#/jobs/${threeId}`);
  await waitText(page, '#job-status', 'succeeded', `job ${threeId} on its page`);
  await waitInPage(page, 'the note on the arms not offered (#dispatch-hidden)', () =>
    (document.querySelector('#dispatch-hidden')?.textContent || '').includes('another joint count'));
  const options = await page.evaluate(() => [...document.querySelector('#dispatch-driver').options].map((o) => o.value));
  check(!options.includes(ARM), `the 3-joint job offers ${ARM} (2 joints): ${JSON.stringify(options)}`);
}
