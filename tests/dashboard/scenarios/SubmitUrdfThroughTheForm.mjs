// Issue 13: a URDF robot through the submit form. First an example whose robot names a URDF by
// "urdf_file": picked in the page it holds the file's text inline and lists the joints the
// daemon finds. Then the robot kind is switched to URDF and a
// .urdf file is loaded through the form's file input (#urdf-file); its tree branches, so the
// form says a tip is required; with the tip chosen it lists the chain's actuated joints (fixed
// joints left out) and sizes the actuator rows to them, each labelled by its joint name. The
// daemon's 400 for a URDF with a negative mass shows beside the file input. The
// actuators are filled, a fourier trajectory chosen and the task submitted: the page sends the
// editor's task with the file's text inline, the job succeeds, the daemon's joint_names are the
// names the form showed, the springs shown are the API's exactly, the springs table, the plots'
// legends and the sweep headings are labelled by joint name, and the result's warnings are
// listed (two are put in the job's answer when the daemon gives none).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {
  check, chooseExample, checkPlots, checkSprings, getJob, isDeepStrictEqual, openWithToken,
  submitJob, waitHash, waitInPage, waitJob, waitText, waitVisible,
} from './lib.mjs';

const FILE = 'table3_sea_j2_optimize.json';
const NAMES = ['shoulder_yaw', 'shoulder_pitch', 'elbow_pitch'];

// A small 3-DoF spatial arm (mass and size of the paper's planar arms). A camera is mounted off
// base_link, so the tree branches there and a tip must be named; fixed joints at the base and
// the tool are on the path but not actuated.
const inertial = (mass, z, i) => `<inertial><origin xyz="${z}" rpy="0 0 0"/><mass value="${mass}"/>` +
  `<inertia ixx="${i}" ixy="0" ixz="0" iyy="${i}" iyz="0" izz="${i}"/></inertial>`;
const URDF = `<?xml version="1.0"?>
<robot name="dash_test_arm">
  <link name="world"/>
  <link name="base_link">${inertial(0.5, '0 0 0.02', 0.0002)}</link>
  <link name="camera_link"/>
  <link name="upper_arm">${inertial(0.2, '0 0 0.01', 0.00005)}</link>
  <link name="forearm">${inertial(0.3, '0.05 0 0', 0.0002)}</link>
  <link name="hand">${inertial(0.05, '0.03 0 0', 0.00001)}</link>
  <link name="tool0"/>
  <joint name="world_to_base" type="fixed"><parent link="world"/><child link="base_link"/></joint>
  <joint name="camera_mount" type="fixed"><parent link="base_link"/><child link="camera_link"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 0"/></joint>
  <joint name="shoulder_yaw" type="continuous"><parent link="base_link"/><child link="upper_arm"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 0 1"/><dynamics damping="0.01"/></joint>
  <joint name="shoulder_pitch" type="revolute"><parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/><dynamics damping="0.01"/></joint>
  <joint name="elbow_pitch" type="revolute"><parent link="forearm"/><child link="hand"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/><dynamics damping="0.005"/></joint>
  <joint name="tool_mount" type="fixed"><parent link="hand"/><child link="tool0"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/></joint>
</robot>
`;

const editorTask = (page) => page.evaluate(() => JSON.parse(document.querySelector('#task-json').value));

async function fill(page, pointer, value) {
  const sel = `[data-path="${pointer}"]`;
  await waitVisible(page, sel, `the form input ${pointer}`);
  await page.fill(sel, value);
  await page.locator(sel).blur();
}

// An example whose robot names its URDF by urdf_file (examples/robots/): picked in the page, it
// comes with the file's text inline, its joints listed as the daemon finds them.
async function urdfExample(t) {
  const { page } = t;
  const file = fs.readdirSync(t.examples).filter((f) => f.endsWith('.json')).sort().find((f) => {
    const e = t.example(f);
    return typeof e.robot?.urdf_file === 'string' && e.trajectory?.fourier;
  });
  check(file, `no example in ${t.examples} has a robot with "urdf_file" and a fourier trajectory`);
  const example = await chooseExample(t, file);
  const text = fs.readFileSync(path.join(t.examples, example.robot.urdf_file), 'utf8');
  const task = await editorTask(page);
  const want = structuredClone(example);
  delete want.robot.urdf_file;
  want.robot.urdf = text;
  check(isDeepStrictEqual(task, want),
    `the editor does not hold ${file} with ${example.robot.urdf_file} inline: robot ${JSON.stringify(task.robot).slice(0, 300)}`);
  check(await page.inputValue('#robot-kind') === 'urdf', `#robot-kind is not "urdf" for ${file}`);
  await waitVisible(page, '#urdf-joints', `the joints of ${example.robot.urdf_file}`);
  const names = await page.evaluate(() => [...document.querySelectorAll('#urdf-joints li')].map((li) => li.getAttribute('data-joint-name')));
  check(names.length === example.actuator.joints.length,
    `#urdf-joints lists ${JSON.stringify(names)} for ${file}, which has ${example.actuator.joints.length} actuators`);
  await t.shot('00-urdf-example');
  const id = await submitJob(t, task);
  const job = await waitJob(t, id);
  check(isDeepStrictEqual(job.result.joint_names, names),
    `the daemon's joint_names of ${file} are ${JSON.stringify(job.result.joint_names)}; the form listed ${JSON.stringify(names)}`);
  t.log(`${file}: joints ${JSON.stringify(names)}`);
}

async function run(t, urdfPath, badPath) {
  const { page } = t;
  await openWithToken(t, t.tokens.admin, 'admin', '#/submit');
  await waitHash(page, '^#/submit$', 'the submit page');
  await urdfExample(t);
  await chooseExample(t, FILE);

  // The robot kind: URDF. Nothing is loaded yet.
  await waitVisible(page, '#robot-kind', 'the robot kind chooser');
  await page.selectOption('#robot-kind', 'urdf');
  await waitVisible(page, '#urdf-file', 'the URDF file input after choosing the URDF robot kind');
  const accept = await page.getAttribute('#urdf-file', 'accept');
  check(accept === '.urdf,.xml', `#urdf-file accepts ${JSON.stringify(accept)}, not ".urdf,.xml"`);
  const pathAttr = await page.getAttribute('#urdf-file', 'data-path');
  check(pathAttr === '/robot/urdf', `#urdf-file has data-path ${JSON.stringify(pathAttr)}, not /robot/urdf`);
  let task = await editorTask(page);
  check(task.robot && !('links' in task.robot) && 'urdf' in task.robot,
    `after choosing URDF the editor's robot is ${JSON.stringify(task.robot)}`);

  // The file: its tree branches at base_link, so a tip is required.
  await page.setInputFiles('#urdf-file', urdfPath);
  await waitInPage(page, 'the editor to hold the loaded URDF text',
    (text) => {
      try {
        return JSON.parse(document.querySelector('#task-json').value).robot.urdf === text;
      } catch {
        return false;
      }
    }, URDF);
  await waitVisible(page, '#urdf-message', 'the message that the tree branches and a tip is required');
  const message = (await page.textContent('#urdf-message')).trim();
  check(/tip is required/.test(message) && message.includes('base_link'),
    `#urdf-message reads ${JSON.stringify(message)}, not that the tree branches at base_link and a tip is required`);
  check((await page.locator('#urdf-joints').count()) === 0, '#urdf-joints is shown though the chain has no tip yet');
  await t.shot('01-urdf-needs-tip');

  // The tip: the joints of the chain world → tool0, without the fixed ones.
  const tipOptions = await page.evaluate(() => [...document.querySelectorAll('[data-path="/robot/tip"] option')].map((o) => o.value));
  check(tipOptions.includes('tool0') && tipOptions.includes('camera_link'),
    `the tip chooser offers ${JSON.stringify(tipOptions)}, not the URDF's links`);
  await page.selectOption('[data-path="/robot/tip"]', 'tool0');
  await waitVisible(page, '#urdf-joints', 'the list of the chain\'s joints once the tip is chosen');
  const shown = await page.evaluate(() => [...document.querySelectorAll('#urdf-joints li')].map((li) => ({
    name: li.getAttribute('data-joint-name'), text: li.textContent.trim(),
  })));
  check(isDeepStrictEqual(shown.map((s) => s.name), NAMES),
    `#urdf-joints lists ${JSON.stringify(shown)}, not the actuated joints ${JSON.stringify(NAMES)}`);
  for (const s of shown) check(s.text.includes(s.name), `#urdf-joints li ${s.name} reads ${JSON.stringify(s.text)}`);
  check((await page.locator('#urdf-message').count()) === 0, '#urdf-message is still shown with the tip chosen');

  // The actuator rows: one per joint, labelled by its name.
  const blocks = await page.evaluate(() => [...document.querySelectorAll('[data-group^="/actuator/joints/"]')]
    .map((b) => ({ name: b.getAttribute('data-joint-name'), title: b.querySelector('.block-title')?.textContent.trim() })));
  check(blocks.length === NAMES.length, `the form has ${blocks.length} actuator rows (${JSON.stringify(blocks)}), not ${NAMES.length}`);
  blocks.forEach((b, j) => check(b.name === NAMES[j] && b.title.includes(NAMES[j]),
    `actuator row ${j + 1} is labelled ${JSON.stringify(b)}, not ${NAMES[j]}`));
  task = await editorTask(page);
  check(task.robot.tip === 'tool0', `the editor's robot.tip is ${JSON.stringify(task.robot.tip)}`);
  check(Array.isArray(task.actuator.joints) && task.actuator.joints.length === NAMES.length,
    `the editor's actuator.joints has ${task.actuator?.joints?.length} entries, not ${NAMES.length}`);
  await t.shot('02-urdf-joints');

  // A URDF the daemon refuses (a negative mass): its 400 shows beside the URDF input.
  await page.setInputFiles('#urdf-file', badPath);
  await waitInPage(page, 'the editor to hold the refused URDF text', () => {
    try {
      return JSON.parse(document.querySelector('#task-json').value).robot.urdf.includes('value="-0.3"');
    } catch {
      return false;
    }
  });
  const refused = page.waitForResponse((res) => res.request().method() === 'POST' && new URL(res.url()).pathname === '/v1/jobs',
    { timeout: 15000 }).catch(() => null);
  await page.click('#submit-button');
  const answer = await refused;
  check(answer, 'clicking #submit-button with the refused URDF sent no POST /v1/jobs within 15 s');
  check(answer.status() === 400, `the POST /v1/jobs of a URDF with a negative mass answered ${answer.status()}, not 400`);
  const again = await t.api('POST', '/v1/jobs', { token: t.tokens.admin, body: answer.request().postData() });
  check(again.status === 400 && again.json?.error?.path === '/robot/urdf',
    `POST /v1/jobs of the page's task with a negative mass answered ${again.status} ${again.text.slice(0, 300)}, not 400 at /robot/urdf`);
  const errorSel = '.field-error[data-error-for="/robot/urdf"]';
  await waitVisible(page, errorSel, 'the error beside the URDF input');
  const beside = await page.evaluate((sel) => {
    const err = document.querySelector(sel);
    const input = document.querySelector('#urdf-file');
    return { same: Boolean(err && input && input.closest('.field') && err.closest('.field') === input.closest('.field')), text: err?.textContent.trim() };
  }, errorSel);
  check(beside.same, `${errorSel} is not in the .field of #urdf-file`);
  check(beside.text.includes(again.json.error.message),
    `${errorSel} reads ${JSON.stringify(beside.text)}; the API's message is ${JSON.stringify(again.json.error.message)}`);
  check(await page.evaluate(() => location.hash) === '#/submit', 'the page left #/submit after a refused submit');
  await t.shot('03-urdf-refused');

  // The good file again: the tip stays (tool0 is one of its links), so do the joints.
  await page.setInputFiles('#urdf-file', urdfPath);
  await waitInPage(page, 'the editor to hold the good URDF again',
    (text) => {
      try {
        return JSON.parse(document.querySelector('#task-json').value).robot.urdf === text;
      } catch {
        return false;
      }
    }, URDF);
  await waitVisible(page, '#urdf-joints', 'the list of the chain\'s joints after loading the file again');
  check((await page.locator(errorSel).count()) === 0, 'the refused URDF\'s error is still shown after loading another file');

  // Gravity, the actuators, a fourier trajectory.
  await fill(page, '/robot/gravity/2', '-9.81');
  for (let j = 0; j < NAMES.length; ++j) {
    await fill(page, `/actuator/joints/${j}/motor_inertia`, String([0.004, 0.002, 0.001][j]));
    await fill(page, `/actuator/joints/${j}/stiffness/min`, '0.01');
    // the first joint's optimum (about 0.036 N·m/rad) lies above its K max: on the bound, a warning
    await fill(page, `/actuator/joints/${j}/stiffness/max`, j === 0 ? '0.02' : '20');
  }
  await page.selectOption('#trajectory-kind', 'fourier');
  await waitVisible(page, '[data-path="/trajectory/fourier/joints/2/cos"]', 'the fourier rows of the three joints');
  await fill(page, '/trajectory/fourier/period', '2');
  await fill(page, '/trajectory/fourier/joints/1/cos', '0.4');
  await fill(page, '/trajectory/fourier/joints/2/sin', '0.3');
  task = await editorTask(page);
  check(isDeepStrictEqual(task.robot.gravity, [0, 0, -9.81]), `the editor's robot.gravity is ${JSON.stringify(task.robot.gravity)}`);
  check(task.actuator.joints[1].motor_inertia === 0.002 && task.actuator.joints[2].stiffness.max === 20,
    `the editor's actuators do not follow the form: ${JSON.stringify(task.actuator.joints)}`);
  check(task.trajectory.fourier && task.trajectory.fourier.period === 2 && task.trajectory.fourier.joints.length === 3 &&
    isDeepStrictEqual(task.trajectory.fourier.joints[1].cos, [0.4]),
  `the editor's trajectory does not follow the form: ${JSON.stringify(task.trajectory)}`);
  await t.shot('04-urdf-form-filled');

  // Submit: the page sends the editor's task, the URDF inline.
  const posted = page.waitForRequest((r) => r.method() === 'POST' && new URL(r.url()).pathname === '/v1/jobs',
    { timeout: 15000 }).catch(() => null);
  await waitVisible(page, '#submit-button', 'the submit button');
  await page.click('#submit-button');
  const request = await posted;
  check(request, 'clicking #submit-button sent no POST /v1/jobs within 15 s');
  const sent = JSON.parse(request.postData());
  check(isDeepStrictEqual(sent, task), `the page sent another task than its editor's:\nsent ${JSON.stringify(sent).slice(0, 600)}`);
  check(sent.robot.urdf === URDF && !('urdf_file' in sent.robot), 'the page did not send the file\'s URDF text inline');

  const id = await waitHash(page, '^#/jobs/([^/]+)$', 'the job page after a successful submit');
  t.log(`job ${id}`);
  await waitText(page, '#job-status', 'succeeded', `job ${id} to succeed on its page`, 120000);
  await waitVisible(page, '#springs-table', 'the springs table');
  await t.shot('05-urdf-job-page');

  const job = await getJob(t, id);
  const r = job.result;
  check(isDeepStrictEqual(r.joint_names, NAMES),
    `the daemon's joint_names ${JSON.stringify(r.joint_names)} are not the names the form showed ${JSON.stringify(NAMES)}`);
  await checkSprings(t, r, `job ${id}`);

  // Labelled by joint name: the springs table, the plots' legends, the sweep headings.
  const rows = await page.evaluate(() => [...document.querySelectorAll('#springs-table tr[data-joint]')]
    .map((tr) => ({ name: tr.getAttribute('data-joint-name'), label: tr.querySelector('th')?.textContent.trim() })));
  rows.forEach((row, j) => check(row.name === NAMES[j] && row.label === NAMES[j],
    `#springs-table row ${j} is labelled ${JSON.stringify(row)}, not ${NAMES[j]}`));
  for (const [plot, sym] of [['#plot-q', 'q'], ['#plot-tau', 'τ']]) {
    const labels = await waitInPage(page, `the legend of ${plot}`, (sel) => {
      const l = [...document.querySelectorAll(`${sel} .u-legend .u-series .u-label`)].map((e) => e.textContent.trim());
      return l.length > 1 ? l : null;
    }, plot);
    for (const name of NAMES) {
      check(labels.includes(`${sym} ${name}`), `the legend of ${plot} reads ${JSON.stringify(labels)}, without "${sym} ${name}"`);
    }
  }
  const sweepHeads = await page.evaluate(() => [0, 1, 2].map((j) =>
    document.querySelector(`#plot-sweep-${j}`)?.closest('.plot-cell')?.querySelector('h3')?.textContent.trim() ?? null));
  sweepHeads.forEach((head, j) => check(head && head.startsWith(`${NAMES[j]}:`),
    `the sweep of joint ${j + 1} is headed ${JSON.stringify(head)}, not by ${NAMES[j]}`));

  // The result's warnings.
  const warnings = Array.isArray(r.warnings) ? r.warnings : [];
  check(Array.isArray(r.warnings), `the result has no warnings array: ${JSON.stringify(r.warnings)}`);
  const listed = await page.evaluate(() => [...document.querySelectorAll('#job-warnings li')].map((li) => li.textContent.trim()));
  check(isDeepStrictEqual(listed, warnings),
    `#job-warnings lists ${JSON.stringify(listed)}; the result's warnings are ${JSON.stringify(warnings)}`);
  t.log(`warnings: ${JSON.stringify(warnings)}`);
  if (!warnings.length) {
    // The daemon gave none: the page's list is checked on the same job with two put in its answer.
    check((await page.locator('#job-warnings').count()) === 0, '#job-warnings is shown for a result without warnings');
    const injected = ['first made-up warning', 'second made-up warning: joint "elbow_pitch"'];
    const jobPath = `/v1/jobs/${encodeURIComponent(id)}`;
    const isJob = (u) => u.pathname === jobPath;
    await page.route(isJob, async (route) => {
      const res = await route.fetch();
      const doc = await res.json();
      doc.result.warnings = injected;
      await route.fulfill({ response: res, json: doc });
    });
    await page.reload({ waitUntil: 'load' });
    await waitText(page, '#job-status', 'succeeded', `job ${id} after a reload`);
    await waitVisible(page, '#job-warnings', 'the warnings list of a result with warnings');
    const shownWarnings = await page.evaluate(() => [...document.querySelectorAll('#job-warnings li')].map((li) => li.textContent.trim()));
    check(isDeepStrictEqual(shownWarnings, injected), `#job-warnings lists ${JSON.stringify(shownWarnings)}, not ${JSON.stringify(injected)}`);
    await page.unroute(isJob);
    await t.shot('06-urdf-job-warnings');
  }

  await checkPlots(t, ['#plot-savings', '#plot-q', '#plot-qd', '#plot-theta', '#plot-tau', '#plot-sweep-0',
    '#plot-sweep-1', '#plot-sweep-2']);
  await t.shot('07-urdf-job-plots');
}

export default async function (t) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'springtune-urdf-'));
  const file = path.join(dir, 'dash_test_arm.urdf');
  fs.writeFileSync(file, URDF);
  const bad = path.join(dir, 'dash_test_arm_bad.urdf');
  fs.writeFileSync(bad, URDF.replace('<mass value="0.3"/>', '<mass value="-0.3"/>'));
  t.expectError(400, 'POST', /^\/v1\/jobs$/, 'a URDF with a negative mass is submitted on purpose');
  try {
    await run(t, file, bad);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}
