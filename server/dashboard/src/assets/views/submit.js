// views/submit.js: the submit page (#/submit). Start from an example (#example-select), edit
// the common fields in the form or anything in the JSON editor (#task-json), submit
// (POST /v1/jobs); a 400 puts the API's message next to the field its path names, a 202 opens
// the job's page. An example whose robot names a URDF file ("urdf_file", which only the CLI
// reads) gets that file from the assets (assembled from examples/robots/) inlined as "urdf".

import { post, getAsset, ApiError } from '../api.js';
import { h, card, replaceChildren } from '../dom.js';
import { TaskForm } from '../task_form.js';
import { taskSummary, withUrdfText } from '../task_model.js';
import { canSubmit } from '../session.js';

// kept while the page is open: coming back to #/submit shows the task as it was left
let draft = null;
let draftExample = '';
let draftSource = '';
let examples = null; // [{file, name, task, urdfSource}]
const EXAMPLES = '/assets/examples/';

/** The task the submit page opens with next (a job's "Edit and resubmit"). */
export function setDraft(task) {
  draft = task;
  draftExample = '';
  draftSource = '';
}

/** GET of an asset as text. */
async function getText(path) {
  let response;
  try {
    response = await fetch(path, { cache: 'no-store' });
  } catch (err) {
    throw new ApiError(0, 'network', `cannot load ${path}: ${err.message || err}`, undefined, `GET ${path}`);
  }
  if (!response.ok) throw new ApiError(response.status, 'not_found', `cannot load ${path}: ${response.status}`, undefined, `GET ${path}`);
  return response.text();
}

/**
 * Inlines the URDF an example names by "urdf_file" (relative to the example, as the CLI reads
 * it) from the assets; returns the file's asset path, or '' when the task names none. A file
 * that is not there leaves the task as it is: the daemon's 400 (/robot/urdf_file) then shows
 * beside the URDF input.
 */
export async function inlineUrdfFile(task) {
  const robot = task && task.robot;
  if (!robot || typeof robot !== 'object' || typeof robot.urdf_file !== 'string') return '';
  const url = new URL(robot.urdf_file, new URL(EXAMPLES, window.location.origin));
  if (url.origin !== window.location.origin || !url.pathname.startsWith(EXAMPLES)) return '';
  const text = await getText(url.pathname);
  task.robot = withUrdfText(robot, text);
  return `examples/${url.pathname.slice(EXAMPLES.length)}`;
}

async function loadExamples() {
  if (examples) return examples;
  const index = await getAsset('/assets/examples/index.json');
  const list = Array.isArray(index) ? index : [];
  const loaded = await Promise.all(list.map(async (e) => {
    let task;
    try {
      task = await getAsset(`${EXAMPLES}${encodeURIComponent(e.file)}`);
    } catch {
      return null;
    }
    let urdfSource = '';
    try {
      urdfSource = await inlineUrdfFile(task);
    } catch (err) {
      console.warn(`example ${e.file}: ${err.message}`);
    }
    return { file: e.file, name: e.name || e.file, task, urdfSource };
  }));
  examples = loaded.filter(Boolean);
  return examples;
}

function optionText(e) {
  const short = e.name.split(/[:.(]/)[0].trim();
  const label = short && short.length <= 48 ? short : `${e.name.slice(0, 45).trim()}…`;
  return `${e.file.replace(/\.json$/, '')} — ${label}`;
}

function idempotencyKey() {
  if (window.crypto && crypto.randomUUID) return crypto.randomUUID();
  return `k${Date.now().toString(36)}${Math.random().toString(36).slice(2)}`;
}

export function mount(root, params, ctx) {
  const select = h('select', { id: 'example-select', disabled: true },
    h('option', { value: '' }, 'loading examples…'));
  const formRoot = h('div', { id: 'task-form', class: 'task-form' });
  const editor = h('textarea', { id: 'task-json', spellcheck: 'false', autocomplete: 'off', wrap: 'off', rows: 30 });
  const jsonField = h('div', { id: 'json-field', class: 'field json-field' },
    h('label', { for: 'task-json' }, 'Task document (JSON)'), editor);
  const button = h('button', { id: 'submit-button', type: 'button', 'data-needs': 'submit', class: 'primary' }, 'Submit task');
  const status = h('div', { id: 'submit-status', class: 'form-status', 'aria-live': 'polite' });
  const summary = h('div', { class: 'summary-line' });

  const form = new TaskForm({
    root: formRoot,
    editor,
    jsonField,
    onChange: (task) => {
      draft = task;
      draftSource = form.urdfSource;
      summary.textContent = taskSummary(task);
    },
  });

  select.addEventListener('change', () => {
    const e = examples && examples.find((x) => x.file === select.value);
    if (!e) return;
    draftExample = e.file;
    form.setTask(e.task, { urdfSource: e.urdfSource });
    replaceChildren(status);
    select.title = e.name;
  });

  let busy = false;
  button.addEventListener('click', async () => {
    if (busy) return;
    form.clearErrors();
    replaceChildren(status);
    const body = form.body();
    busy = true;
    button.disabled = true;
    status.append(h('span', { class: 'muted' }, 'submitting…'));
    try {
      const answer = await post('/v1/jobs', body, { headers: { 'Idempotency-Key': idempotencyKey() } });
      replaceChildren(status, h('span', { class: 'ok-line' }, `queued as ${answer.id}`));
      ctx.go(`#/jobs/${encodeURIComponent(answer.id)}`);
    } catch (err) {
      replaceChildren(status);
      if (err instanceof ApiError && err.status === 400) {
        const { element, input } = form.showApiError(err);
        status.append(h('div', { class: 'form-error' },
          h('strong', null, 'The daemon refused the task. '),
          err.path ? h('code', null, err.path) : null, err.path ? ' ' : null,
          h('a', { href: '#', class: 'jump', on: { click: (e) => { e.preventDefault(); (input || element).scrollIntoView({ block: 'center' }); if (input) input.focus(); } } }, 'show')));
        (input || element).scrollIntoView({ block: 'center', behavior: 'smooth' });
      } else {
        status.append(h('div', { class: 'form-error' }, err.message));
        ctx.notify(err, { context: 'submitting the task' });
      }
    } finally {
      busy = false;
      button.disabled = false;
    }
  });

  root.append(
    h('div', { class: 'page-head' },
      h('h1', null, 'Submit a task'),
      h('div', { class: 'page-tools' },
        h('label', { for: 'example-select', class: 'inline-label' }, 'Start from'), select)),
    h('p', { class: 'banner', hidden: canSubmit() }, 'This token may not submit: the task can be edited here but not submitted.'),
    h('div', { class: 'submit-layout' },
      h('div', { class: 'submit-form' }, card(null, { class: 'form-card' }, summary, formRoot)),
      h('div', { class: 'submit-side' },
        card(null, { class: 'editor-card' },
          jsonField,
          h('div', { class: 'submit-actions' }, button, status),
          h('p', { class: 'help' }, 'The form edits the common fields; everything else (integration, samples, catalogue, …) is edited here. Schema: proto/README.md.')))));

  let alive = true;
  loadExamples().then((list) => {
    if (!alive) return;
    replaceChildren(select,
      h('option', { value: '' }, '— choose an example —'),
      list.map((e) => h('option', { value: e.file, title: e.name }, optionText(e))));
    select.disabled = false;
    if (draft) {
      select.value = draftExample;
      form.setTask(draft, { urdfSource: draftSource });
    } else {
      const first = list.find((e) => e.file === 'table3_sea_j2_optimize.json') || list[0];
      if (first) {
        draftExample = first.file;
        select.value = first.file;
        form.setTask(first.task, { urdfSource: first.urdfSource });
      } else {
        form.setTask({});
      }
    }
  }).catch((err) => {
    if (!alive) return;
    replaceChildren(select, h('option', { value: '' }, 'no examples'));
    ctx.notify(err, { context: 'loading the examples' });
    form.setTask(draft || {});
  });

  return () => {
    alive = false;
    form.flush();
  };
}
