// Issue 6: a field the API refuses shows the API's message beside that field (in the same
// .field as its input), and nothing is stored: a negative link mass, and a waypoint time past
// the period (inside a nested array).
import {
  check, chooseExample, fail, listJobIds, openWithToken, pointerGet, pointerSet, waitHash,
  waitInPage, waitVisible,
} from './lib.mjs';

const FILE = 'table3_sea_j2_optimize.json';

const CASES = [
  { step: 'mass', pointer: '/robot/links/1/mass', value: '-0.2' },
  { step: 'waypoint-time', pointer: '/trajectory/optimize/waypoints/1/time', value: '7' },
];

async function badField(t, { step, pointer, value }, n) {
  const { page } = t;
  const input = `[data-path="${pointer}"]`;
  const errorSel = `.field-error[data-error-for="${pointer}"]`;

  // What the API says about the example with that one field changed, asked from node.
  const task = pointerSet(t.example(FILE), pointer, Number(value));
  const direct = await t.api('POST', '/v1/jobs', { token: t.tokens.admin, body: task });
  check(direct.status === 400, `POST /v1/jobs of ${FILE} with ${pointer} = ${value} answered ${direct.status}, not 400: ${direct.text}`);
  const apiError = direct.json.error;
  check(apiError.path === pointer, `the API blames ${apiError.path}, not ${pointer}: ${direct.text}`);

  await waitHash(page, '^#/submit$', 'the submit page');
  await chooseExample(t, FILE);
  await waitVisible(page, input, `the form input of ${pointer}`);
  await page.fill(input, value);
  await page.locator(input).blur(); // as a user leaving the field: input and change have fired
  await waitInPage(page, `#task-json to follow the form (${pointer} = ${value})`, ([p, v]) => {
    try {
      let d = JSON.parse(document.querySelector('#task-json').value);
      for (const k of p.split('/').slice(1)) d = d[k];
      return d === v;
    } catch {
      return false;
    }
  }, [pointer, Number(value)]);
  await t.shot(`${n}-${step}-entered`);

  const posted = page.waitForResponse((r) => r.request().method() === 'POST' && new URL(r.url()).pathname === '/v1/jobs',
    { timeout: 15000 }).catch(() => null);
  await page.click('#submit-button');
  const response = await posted;
  check(response, `clicking #submit-button with ${pointer} = ${value} sent no POST /v1/jobs within 15 s`);
  check(response.status() === 400, `the page's POST /v1/jobs answered ${response.status()}, not 400`);
  const sent = JSON.parse(response.request().postData());
  check(pointerGet(sent, pointer) === Number(value), `the page sent ${pointer} = ${pointerGet(sent, pointer)}, not ${value}`);
  // The same task the page sent, from node: its message is the one to show.
  const same = await t.api('POST', '/v1/jobs', { token: t.tokens.admin, body: response.request().postData() });
  check(same.status === 400 && same.json.error.path === pointer,
    `POST /v1/jobs of the page's body answered ${same.status} ${same.text}`);
  check(same.json.error.code === apiError.code, `the page's task fails with ${same.json.error.code}, the example's with ${apiError.code}`);
  const message = same.json.error.message;

  await waitVisible(page, errorSel, `the error beside ${pointer}`);
  const where = await page.evaluate(([inp, err]) => {
    const i = document.querySelector(inp);
    const errs = [...document.querySelectorAll(err)];
    return {
      texts: errs.map((e) => e.textContent.trim()),
      sameField: errs.map((e) => i !== null && e.closest('.field') !== null && e.closest('.field') === i.closest('.field')),
      inputHasField: i !== null && i.closest('.field') !== null,
    };
  }, [input, errorSel]);
  check(where.inputHasField, `the input ${input} is inside no .field element`);
  const k = where.sameField.indexOf(true);
  check(k >= 0, `${errorSel} is not in the .field of ${input} (${where.texts.length} found: ${JSON.stringify(where)})`);
  check(where.texts[k].includes(message),
    `${errorSel} reads ${JSON.stringify(where.texts[k])}; the API's message is ${JSON.stringify(message)}`);
  const stay = await page.evaluate(() => location.hash);
  check(stay === '#/submit', `after a refused submit the page went to ${stay}`);
  await t.shot(`${n}-${step}-error`);
}

export default async function (t) {
  const { page } = t;
  t.expectError(400, 'POST', /^\/v1\/jobs$/, 'the bad fields are submitted on purpose');
  await openWithToken(t, t.tokens.admin, 'admin', '#/submit');
  const before = await listJobIds(t);

  await badField(t, CASES[0], '01');
  // The second on a fresh page, so the first error cannot count for it.
  await page.reload({ waitUntil: 'load' });
  await waitInPage(page, 'the role after a reload (the token kept in sessionStorage)',
    () => document.querySelector('#role')?.textContent.trim() === 'admin');
  await badField(t, CASES[1], '02');

  const after = await listJobIds(t);
  if (JSON.stringify(after) !== JSON.stringify(before)) {
    fail(`refused submits changed GET /v1/jobs: before ${JSON.stringify(before)}, after ${JSON.stringify(after)}`);
  }
  check(before.length === 0, `a fresh daemon lists jobs: ${JSON.stringify(before)}`);
}
