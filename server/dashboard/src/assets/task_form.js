// task_form.js: the task form and its JSON editor, kept in step. One task object is the source
// of truth: every input carries `data-path` (the JSON pointer of the field it edits) and writes
// its value there (numbers as numbers, checkboxes as booleans, an emptied input removes the
// member); the editor (#task-json) shows JSON.stringify(task, null, 2), and editing it re-parses
// and re-renders the form. The API's validation errors are placed next to the input their
// `path` names (or the nearest input above it, or the editor).
//
// The robot is a planar arm ("links") or a URDF chain ("urdf", inline; loaded from a file through
// #urdf-file). For a URDF robot the joints are the actuated joints on the path root → tip, found
// by parsing the XML here (urdf.js); the per-joint rows are sized to them and labelled by name.
//
// What each edit does to the task object is task_model.js (pure, tested by node); this file
// renders the task and turns the form's events into calls of it.

import { h, replaceChildren } from './dom.js';
import { getAt, ptr } from './json_pointer.js';
import {
  KINDS, clone, trajectoryKind, isUrdfRobot, chainOf, jointNames, jointCount, inputValue,
  parseTaskText, setValueAt, removeValueAt, adaptActuator, fitToUrdf, loadUrdfText, defaultRobot,
  useRobot, nextTrajectory, addLink, removeLink, addWaypoint, removeWaypoint, waypointToPoint,
  waypointToQ, addMotor, removeMotor,
} from './task_model.js';

let uid = 0;
const inputId = (path) => `f${++uid}-${path.replace(/[^a-zA-Z0-9]+/g, '-')}`;

export class TaskForm {
  /**
   * root: the element the form renders into; editor: the #task-json textarea; jsonField: the
   * editor's .field (#json-field); onChange(task) after every change.
   */
  constructor({ root, editor, jsonField, onChange }) {
    this.root = root;
    this.editor = editor;
    this.jsonField = jsonField;
    this.onChange = onChange || (() => {});
    this.task = {};
    this.parseError = null;
    this.stash = {}; // trajectories of the other kinds, to switch back to
    this.robotStash = {}; // the robot block of the other kind (planar, urdf), to switch back to
    this.urdfSource = ''; // where the URDF text came from (a file name), for the form's note
    this.options = new Map(); // data-path -> field options (prune, array element)
    this.debounce = 0;

    root.addEventListener('input', (e) => this.onInput(e));
    root.addEventListener('change', (e) => this.onInput(e));
    root.addEventListener('click', (e) => this.onAction(e));
    editor.addEventListener('input', () => {
      clearTimeout(this.debounce);
      this.debounce = setTimeout(() => this.readEditor(), 350);
    });
    editor.addEventListener('blur', () => this.flush());
  }

  /** Loads a task: both form and editor show it. `urdfSource`: where its URDF came from. */
  setTask(task, { urdfSource = '' } = {}) {
    this.task = clone(task) || {};
    this.stash = {};
    this.robotStash = {};
    this.urdfSource = urdfSource;
    this.parseError = null;
    this.showParseError(null);
    this.renderForm();
    this.writeEditor();
    this.onChange(this.task);
  }

  /** Reads the editor now if an edit is waiting. */
  flush() {
    if (this.debounce) {
      clearTimeout(this.debounce);
      this.debounce = 0;
      this.readEditor();
    }
  }

  /** What to send: the task, or the editor's text as it is when it does not parse. */
  body() {
    this.flush();
    return this.parseError ? this.editor.value : JSON.stringify(this.task);
  }

  writeEditor() {
    this.editor.value = JSON.stringify(this.task, null, 2);
  }

  readEditor() {
    this.debounce = 0;
    const parsed = parseTaskText(this.editor.value);
    if (!parsed.task) {
      this.parseError = parsed.error;
      this.showParseError(parsed.message);
      return;
    }
    this.parseError = null;
    this.showParseError(null);
    this.task = parsed.task;
    this.renderForm();
    this.onChange(this.task);
  }

  showParseError(message) {
    for (const el of this.jsonField.querySelectorAll('.field-error.parse')) el.remove();
    this.editor.classList.toggle('invalid', Boolean(message));
    if (message) {
      this.jsonField.append(h('div', { class: 'field-error parse', 'data-error-for': '' }, message));
    }
  }

  // ---- edits from the form ----

  onInput(event) {
    const input = event.target;
    if (!(input instanceof HTMLElement) || !input.dataset) return;
    if (input.id === 'trajectory-kind') {
      if (event.type === 'change') this.switchKind(input.value);
      return;
    }
    if (input.id === 'robot-kind') {
      if (event.type === 'change') this.switchRobot(input.value);
      return;
    }
    const path = input.dataset.path;
    if (path === undefined) return;
    const kind = input.dataset.kind;
    if (kind === 'file') {
      if (event.type === 'change' && input.files && input.files[0]) this.loadUrdfFile(input.files[0], input);
      return;
    }
    // text-like inputs write on `input`, selects and checkboxes on `change`
    const onChange = kind === 'bool' || kind === 'select';
    if ((event.type === 'change') !== onChange) return;
    const field = input.closest('.field');
    if (field) for (const el of field.querySelectorAll('.field-error')) el.remove();
    input.removeAttribute('aria-invalid');

    if (kind === 'number' && input.validity && input.validity.badInput) return; // mid-typing ("-", "1e"): wait
    const edit = inputValue(kind, { text: input.value, checked: input.checked });
    if (!edit) return; // mid-typing ("1e"): wait
    const opts = this.options.get(path) || {};
    if (edit.remove) removeValueAt(this.task, path, opts);
    else setValueAt(this.task, path, edit.value, opts);

    if (path === '/actuator/type') adaptActuator(this.task);
    const chainEdit = path === '/robot/root' || path === '/robot/tip';
    if (chainEdit) fitToUrdf(this.task);
    if (opts.rerender || chainEdit || path === '/actuator/type') this.renderForm();
    this.writeEditor();
    this.onChange(this.task);
  }

  /** Reads a .urdf file (the #urdf-file input) into robot.urdf. */
  loadUrdfFile(file, input) {
    const field = input.closest('.field');
    const reader = new FileReader();
    reader.onerror = () => {
      if (field) field.append(h('div', { class: 'field-error', 'data-error-for': '/robot/urdf' }, `cannot read ${file.name}: ${reader.error && reader.error.message}`));
    };
    reader.onload = () => {
      loadUrdfText(this.task, String(reader.result));
      this.urdfSource = file.name;
      this.renderForm();
      this.writeEditor();
      this.onChange(this.task);
    };
    reader.readAsText(file);
  }

  /** Switches the robot between a planar arm and a URDF chain (the other one is kept). */
  switchRobot(kind) {
    const urdf = isUrdfRobot(this.task);
    if ((kind === 'urdf') === urdf || (kind !== 'urdf' && kind !== 'planar')) return;
    if (this.task.robot !== undefined) this.robotStash[urdf ? 'urdf' : 'planar'] = this.task.robot;
    useRobot(this.task, this.robotStash[kind] || defaultRobot(kind, jointCount(this.task)));
    this.renderForm();
    this.writeEditor();
    this.onChange(this.task);
  }

  switchKind(kind) {
    const old = trajectoryKind(this.task);
    if (kind === old || !KINDS.includes(kind)) return;
    const current = old ? this.task.trajectory[old] : null;
    if (old) this.stash[old] = current;
    const period = current && current.period;
    this.task.trajectory = { [kind]: nextTrajectory(kind, { stashed: this.stash[kind], joints: jointCount(this.task), period }) };
    this.renderForm();
    this.writeEditor();
    this.onChange(this.task);
  }

  // ---- structural edits (buttons with data-action) ----

  onAction(event) {
    const button = event.target.closest('button[data-action]');
    if (!button || !this.root.contains(button)) return;
    event.preventDefault();
    const i = Number(button.dataset.index);
    const t = this.task;
    switch (button.dataset.action) {
      case 'add-link': addLink(t); break;
      case 'remove-link': removeLink(t, i); break;
      case 'add-waypoint': addWaypoint(t); break;
      case 'remove-waypoint': removeWaypoint(t, i); break;
      case 'waypoint-point': waypointToPoint(t, i); break;
      case 'waypoint-q': waypointToQ(t, i); break;
      case 'add-motor': addMotor(t, i); break;
      case 'remove-motor': removeMotor(t, i); break;
      default: return;
    }
    this.renderForm();
    this.writeEditor();
    this.onChange(this.task);
  }

  // ---- API errors ----

  clearErrors() {
    for (const el of this.root.querySelectorAll('.field-error')) el.remove();
    for (const el of this.jsonField.querySelectorAll('.field-error:not(.parse)')) el.remove();
    for (const el of this.root.querySelectorAll('[aria-invalid]')) el.removeAttribute('aria-invalid');
    for (const el of this.root.querySelectorAll('.group-error')) el.classList.remove('group-error');
  }

  /** The input an error path belongs to: the one editing it, else the nearest one above it. */
  inputFor(path) {
    if (typeof path !== 'string') return null;
    const inputs = [...this.root.querySelectorAll('[data-path]')];
    // a URDF the daemon cannot take as a file name belongs beside the URDF input
    if (path === '/robot/urdf_file') path = '/robot/urdf';
    const exact = inputs.find((el) => el.dataset.path === path);
    if (exact) return exact;
    let best = null;
    for (const el of inputs) {
      const p = el.dataset.path;
      if (p && path.startsWith(`${p}/`) && (!best || p.length > best.dataset.path.length)) best = el;
    }
    return best;
  }

  /** Shows an ApiError of POST /v1/jobs where it belongs; returns the .field-error element. */
  showApiError(error) {
    const path = typeof error.path === 'string' ? error.path : '';
    const input = this.inputFor(error.path);
    const field = (input && input.closest('.field')) || this.jsonField;
    const el = h('div', { class: 'field-error', 'data-error-for': path, role: 'alert' }, error.message);
    field.append(el);
    if (input) {
      input.setAttribute('aria-invalid', 'true');
    } else if (path) {
      // a row or block with no input of its own (a waypoint, the joint list): outline it
      for (const group of this.root.querySelectorAll('[data-group]')) {
        if (group.dataset.group === path) group.classList.add('group-error');
      }
    }
    return { element: el, input };
  }

  // ---- rendering ----

  field(label, path, { kind = 'number', unit, help, options, wide, placeholder, prune, init, rerender, integer, title } = {}) {
    this.options.set(path, { prune, init, rerender });
    const id = inputId(path);
    const value = getAt(this.task, path);
    let input;
    if (kind === 'select') {
      input = h('select', { id, 'data-path': path, 'data-kind': 'select' },
        (options || []).map(([v, text]) => h('option', { value: v }, text)));
      const v = value === undefined || value === null ? '' : String(value);
      if (![...input.options].some((o) => o.value === v)) input.append(h('option', { value: v }, v || '—'));
      input.value = v;
    } else if (kind === 'bool') {
      input = h('input', { id, type: 'checkbox', 'data-path': path, 'data-kind': 'bool', checked: value === true });
    } else if (kind === 'list') {
      input = h('input', {
        id, type: 'text', 'data-path': path, 'data-kind': 'list', placeholder, autocomplete: 'off', spellcheck: 'false',
        value: Array.isArray(value) ? value.join(', ') : value === undefined || value === null ? '' : String(value),
      });
    } else if (kind === 'text') {
      input = h('input', { id, type: 'text', 'data-path': path, 'data-kind': 'text', placeholder, autocomplete: 'off',
        value: value === undefined || value === null ? '' : String(value) });
    } else {
      input = h('input', { id, type: 'number', step: integer ? '1' : 'any', 'data-path': path, 'data-kind': 'number',
        placeholder, inputmode: 'decimal',
        value: typeof value === 'number' ? String(value) : '' });
      if (value !== undefined && value !== null && typeof value !== 'number') {
        // not a number in the JSON: show it, the API will say what is wrong
        input.type = 'text';
        input.value = typeof value === 'string' ? value : JSON.stringify(value);
      }
    }
    const labelEl = h('label', { for: id, title: title || path },
      label, unit ? h('span', { class: 'unit' }, unit) : null);
    return h('div', { class: ['field', kind === 'bool' && 'check', kind === 'select' && 'select', wide && 'wide'], dataset: { field: path } },
      kind === 'bool' ? [input, labelEl] : [labelEl, input],
      help ? h('div', { class: 'help' }, help) : null);
  }

  section(title, ...children) {
    return h('fieldset', { class: 'form-section' }, h('legend', null, title), ...children);
  }

  renderForm() {
    this.options.clear();
    const n = jointCount(this.task);
    const names = jointNames(this.task);
    this.jointLabel = (j) => (names && names[j] ? names[j] : `joint ${j + 1}`);
    replaceChildren(this.root,
      this.renderGeneral(),
      this.renderRobot(n),
      this.renderActuator(n, names),
      this.renderTrajectory(n),
      this.renderOutput());
  }

  /** The robot kind chooser (#robot-kind): planar arm or URDF. */
  robotKindField(urdf) {
    const select = h('select', { id: 'robot-kind' },
      h('option', { value: 'planar' }, 'planar arm (links)'),
      h('option', { value: 'urdf' }, 'URDF: a spatial serial chain'));
    select.value = urdf ? 'urdf' : 'planar';
    return h('div', { class: 'field select' }, h('label', { for: 'robot-kind' }, 'robot'), select);
  }

  renderUrdf() {
    const robot = this.task.robot || {};
    const chain = chainOf(this.task);
    const text = typeof robot.urdf === 'string' ? robot.urdf : '';
    const file = h('input', { id: 'urdf-file', type: 'file', accept: '.urdf,.xml', 'data-path': '/robot/urdf', 'data-kind': 'file' });
    let loaded;
    if (text) {
      const kb = (new Blob([text]).size / 1024).toFixed(1);
      loaded = [
        chain.robotName ? h('span', null, 'robot ', h('code', null, chain.robotName)) : 'a URDF',
        ` (${kb} kB${this.urdfSource ? `, from ${this.urdfSource}` : ''}) is in the task; load another to replace it`,
      ];
    } else if (typeof robot.urdf_file === 'string') {
      loaded = ['the task names ', h('code', null, robot.urdf_file), ': the daemon takes only inline URDF text, load the file here'];
    } else {
      loaded = 'no URDF loaded: choose a .urdf file';
    }
    const links = (chain && chain.links) || [];
    const linkOptions = (none) => [['', none], ...links.map((l) => [l, l])];
    const gravityInit = { at: '/robot/gravity', count: 3, make: (_, i) => [0, 0, -9.81][i] };
    const joints = chain && chain.joints && chain.joints.length
      ? h('ol', { id: 'urdf-joints', class: 'joint-names' },
        chain.joints.map((j, i) => h('li', { dataset: { jointName: j.name, jointType: j.type, joint: String(i) } },
          h('code', null, j.name), h('span', { class: 'muted' }, ` ${j.type}`))))
      : null;
    return [
      h('div', { class: 'row' },
        h('div', { class: 'field wide urdf-field', dataset: { field: '/robot/urdf' } },
          h('label', { for: 'urdf-file', title: '/robot/urdf' }, 'URDF file'),
          file,
          h('div', { class: 'help', id: 'urdf-loaded' }, loaded))),
      h('div', { class: 'row' },
        this.field('root link', '/robot/root', { kind: 'select', options: linkOptions(chain && chain.root && !robot.root ? `default: ${chain.root}` : 'default: the URDF\'s root') }),
        this.field('tip link', '/robot/tip', { kind: 'select', options: linkOptions(chain && chain.tip && !robot.tip ? `default: ${chain.tip}` : 'default: the end of the chain') })),
      h('div', { class: 'row', dataset: { group: '/robot/gravity' } },
        ['x', 'y', 'z'].map((axisName, i) => this.field(`gravity ${axisName}`, `/robot/gravity/${i}`, {
          unit: 'm/s²', placeholder: String([0, 0, -9.81][i]), init: gravityInit, prune: '/robot/gravity', title: 'in the root frame; default [0, 0, −9.81]',
        }))),
      h('div', { class: 'urdf-chain', id: 'urdf-chain' },
        joints ? h('div', { class: 'subhead' }, `Actuated joints, ${chain.root} → ${chain.tip}`) : null,
        joints,
        chain && !chain.ok && text ? h('p', { id: 'urdf-message', class: ['urdf-message', chain.needsTip && 'needs-tip'], role: 'status' }, chain.error) : null,
        chain && !chain.ok && !text && robot.urdf_file ? h('p', { id: 'urdf-message', class: 'urdf-message' }, chain.error) : null),
    ];
  }

  renderGeneral() {
    return this.section('Task',
      h('div', { class: 'row' },
        this.field('name', '/name', { kind: 'text', wide: true, placeholder: 'free text, echoed in the result' })),
      h('div', { class: 'row' },
        this.field('index', '/index', {
          kind: 'select',
          options: [['J1', 'J1: mechanical power² (W²·s)'], ['J2', 'J2: motor torque² (N²·m²·s)'], ['JT', 'JT: supply energy (J per period)']],
          help: 'the index the springs are optimised for; JT needs motor data on every joint',
        })));
  }

  renderRobot(n) {
    if (isUrdfRobot(this.task)) {
      return this.section('Robot',
        h('div', { class: 'row' }, this.robotKindField(true)),
        this.renderUrdf());
    }
    const rows = [];
    for (let j = 0; j < n; ++j) {
      const base = ptr('/robot/links', j);
      rows.push(h('div', { class: 'grid-row', dataset: { group: base } },
        h('div', { class: 'row-label' }, `link ${j + 1}`),
        this.field('length', `${base}/length`, { unit: 'm' }),
        this.field('mass', `${base}/mass`, { unit: 'kg' }),
        this.field('com', `${base}/com`, { unit: 'm', title: 'distance of the centre of mass from the joint' }),
        this.field('inertia', `${base}/inertia`, { unit: 'kg·m²', title: 'about the link\'s own centre of mass' }),
        this.field('damping', `${base}/damping`, { unit: 'N·m·s/rad' }),
        h('button', { type: 'button', class: 'icon', 'data-action': 'remove-link', 'data-index': j, title: `remove link ${j + 1}`, disabled: n <= 1 }, '×')));
    }
    return this.section('Robot',
      h('div', { class: 'row' },
        this.robotKindField(false),
        this.field('plane', '/robot/plane', { kind: 'select', options: [['horizontal', 'horizontal'], ['vertical', 'vertical (gravity along −y)']] })),
      h('div', { class: 'grid', dataset: { group: '/robot/links' } }, rows),
      h('div', { class: 'row-actions' },
        h('button', { type: 'button', class: 'secondary small', 'data-action': 'add-link' }, '+ link'),
        h('span', { class: 'help' }, 'adding or removing a link does the same to the actuators and the trajectory')));
  }

  renderActuator(n, names) {
    const type = getAt(this.task, '/actuator/type');
    const joints = [];
    const count = Math.max(n, (getAt(this.task, '/actuator/joints') || []).length || 0);
    for (let j = 0; j < count; ++j) {
      const base = ptr('/actuator/joints', j);
      const joint = getAt(this.task, base) || {};
      const motor = joint.motor && typeof joint.motor === 'object';
      const name = names && names[j];
      joints.push(h('div', { class: ['joint-block', names && j >= names.length && 'extra'], dataset: { group: base, joint: String(j), jointName: name || '' } },
        h('div', { class: 'block-title' }, `joint ${j + 1}`,
          name ? h('code', { class: 'joint-name' }, name) : null,
          names && j >= names.length ? h('span', { class: 'help' }, ` (the URDF chain has ${names.length} joints)`) : null),
        h('div', { class: 'row' },
          this.field('motor inertia', `${base}/motor_inertia`, { unit: 'kg·m²', title: 'reflected to the link side' }),
          this.field('K min', `${base}/stiffness/min`, { unit: 'N·m/rad' }),
          this.field('K max', `${base}/stiffness/max`, { unit: 'N·m/rad', placeholder: 'unbounded' }),
          this.field('catalogue', `${base}/stiffness/catalogue`, { kind: 'list', unit: 'N·m/rad', placeholder: 'springs the lab owns, e.g. 0.05, 0.1', wide: true })),
        type === 'pea' || joint.preload ? h('div', { class: 'row' },
          this.field('preload min', `${base}/preload/min`, { unit: 'rad' }),
          this.field('preload max', `${base}/preload/max`, { unit: 'rad' })) : null,
        motor ? h('div', { class: 'row' },
          this.field('resistance', `${base}/motor/resistance`, { unit: 'Ω' }),
          this.field('torque constant', `${base}/motor/torque_constant`, { unit: 'N·m/A' }),
          this.field('gear ratio', `${base}/motor/gear_ratio`, { unit: ':1' }),
          this.field('recovery', `${base}/motor/recovery`, { unit: '0..1', title: 'share of braking power recovered' }),
          h('button', { type: 'button', class: 'icon', 'data-action': 'remove-motor', 'data-index': j, title: 'remove the motor data' }, '×'))
          : h('div', { class: 'row-actions' },
            h('button', { type: 'button', class: 'secondary small', 'data-action': 'add-motor', 'data-index': j }, '+ motor data'),
            h('span', { class: 'help' }, 'needed for JT'))));
    }
    return this.section('Actuators',
      h('div', { class: 'row' },
        this.field('type', '/actuator/type', { kind: 'select', options: [['sea', 'SEA: series elastic'], ['pea', 'PEA: parallel elastic']] })),
      h('div', { dataset: { group: '/actuator/joints' } }, joints));
  }

  renderTrajectory(n) {
    const kind = trajectoryKind(this.task);
    const base = kind ? `/trajectory/${kind}` : '';
    const select = h('select', { id: 'trajectory-kind' },
      h('option', { value: '', disabled: true }, '—'),
      KINDS.map((k) => h('option', { value: k }, { fourier: 'fourier: a Fourier series', samples: 'samples: one period of samples', optimize: 'optimize: through waypoints (co-optimised)' }[k])));
    select.value = kind;
    const head = h('div', { class: 'row' },
      h('div', { class: 'field select' }, h('label', { for: 'trajectory-kind' }, 'kind'), select),
      kind ? this.field('period', `${base}/period`, { unit: 's' }) : null);
    let body = null;
    if (kind === 'fourier') body = this.renderFourier(base, n);
    else if (kind === 'samples') body = this.renderSamples(base);
    else if (kind === 'optimize') body = this.renderOptimize(base, n);
    else body = h('p', { class: 'help' }, 'Choose a kind: the trajectory has none (or more than one) of fourier, samples, optimize.');
    return h('fieldset', { class: 'form-section', dataset: { group: '/trajectory' } }, h('legend', null, 'Trajectory'), head, body);
  }

  renderFourier(base, n) {
    const rows = [];
    for (let j = 0; j < n; ++j) {
      const jb = ptr(`${base}/joints`, j);
      rows.push(h('div', { class: 'grid-row', dataset: { group: jb } },
        h('div', { class: 'row-label', title: this.jointLabel(j) }, `q${j + 1}`),
        this.field('offset', `${jb}/offset`, { unit: 'rad' }),
        this.field('cos', `${jb}/cos`, { kind: 'list', unit: 'rad', placeholder: 'a1, a2, …', wide: true }),
        this.field('sin', `${jb}/sin`, { kind: 'list', unit: 'rad', placeholder: 'b1, b2, …', wide: true })));
    }
    return h('div', null,
      h('p', { class: 'help' }, 'q_j(t) = offset + Σ_k cos[k−1]·cos(kΩt) + sin[k−1]·sin(kΩt), Ω = 2π/period'),
      h('div', { class: 'grid', dataset: { group: `${base}/joints` } }, rows));
  }

  renderSamples(base) {
    const q = getAt(this.task, `${base}/q`);
    const N = Array.isArray(q) && Array.isArray(q[0]) ? q[0].length : 0;
    return h('div', null,
      h('div', { class: 'row' },
        this.field('max harmonic', `${base}/max_harmonic`, { integer: true, placeholder: 'all resolved', help: 'harmonics above it are dropped (a low-pass filter)' })),
      h('p', { class: 'help', dataset: { group: `${base}/q` } },
        `${Array.isArray(q) ? q.length : 0} joint row(s) of ${N} uniform samples over one period; edit the samples in the JSON editor.`));
  }

  renderOptimize(base, n) {
    const wps = getAt(this.task, `${base}/waypoints`) || [];
    const urdf = isUrdfRobot(this.task);
    const rows = wps.map((w, i) => {
      const wb = ptr(`${base}/waypoints`, i);
      const byPoint = w && Array.isArray(w.point);
      const coords = [];
      if (byPoint) {
        coords.push(this.field('x', `${wb}/point/0`, { unit: 'm' }), this.field('y', `${wb}/point/1`, { unit: 'm' }));
        if (urdf) coords.push(this.field('z', `${wb}/point/2`, { unit: 'm' }));
        if (!urdf && (n === 2 || (w && w.elbow !== undefined))) {
          coords.push(this.field('elbow', `${wb}/elbow`, { kind: 'select', options: [['up', 'up'], ['down', 'down'], ['', '—']] }));
        }
      } else {
        for (let j = 0; j < n; ++j) coords.push(this.field(`q${j + 1}`, `${wb}/q/${j}`, { unit: 'rad' }));
      }
      return h('div', { class: 'grid-row', dataset: { group: wb } },
        h('div', { class: 'row-label' }, `#${i + 1}`),
        this.field('time', `${wb}/time`, { unit: 's' }),
        coords,
        this.field('at rest', `${wb}/rest`, { kind: 'bool' }),
        h('div', { class: 'row-buttons' },
          h('button', {
            type: 'button', class: 'secondary small', 'data-action': byPoint ? 'waypoint-q' : 'waypoint-point', 'data-index': i,
            disabled: !byPoint && !urdf && n < 2, title: byPoint ? 'give the joint angles instead' : 'give the end-effector point instead',
          }, byPoint ? 'use q' : 'use point'),
          h('button', { type: 'button', class: 'icon', 'data-action': 'remove-waypoint', 'data-index': i, title: `remove waypoint ${i + 1}`, disabled: wps.length <= 1 }, '×')));
    });

    const perJoint = [];
    for (let j = 0; j < n; ++j) {
      const lim = ptr(`${base}/joint_limits`, j);
      const init = (make) => ({ at: `${base}/joint_limits`, count: n, make });
      perJoint.push(h('div', { class: 'grid-row' },
        h('div', { class: 'row-label' }, this.jointLabel(j)),
        this.field('q min', `${lim}/min`, { unit: 'rad', placeholder: 'none', prune: `${base}/joint_limits`, init: init(() => ({})) }),
        this.field('q max', `${lim}/max`, { unit: 'rad', placeholder: 'none', prune: `${base}/joint_limits`, init: init(() => ({})) }),
        this.field('torque limit', `${base}/torque_limit/${j}`, { unit: 'N·m', placeholder: 'none', prune: `${base}/torque_limit`, init: { at: `${base}/torque_limit`, count: n, make: () => null } }),
        this.field('speed limit', `${base}/speed_limit/${j}`, { unit: 'rad/s', placeholder: 'none', prune: `${base}/speed_limit`, init: { at: `${base}/speed_limit`, count: n, make: () => null } })));
    }

    return h('div', null,
      h('div', { class: 'subhead' }, 'Waypoints'),
      h('div', { class: 'grid', dataset: { group: `${base}/waypoints` } }, rows),
      h('div', { class: 'row-actions' },
        h('button', { type: 'button', class: 'secondary small', 'data-action': 'add-waypoint' }, '+ waypoint')),
      h('div', { class: 'subhead' }, 'Limits (optional)'),
      h('div', { class: 'grid' }, perJoint),
      h('div', { class: 'subhead' }, 'Optimiser'),
      h('div', { class: 'row' },
        this.field('harmonics', `${base}/harmonics`, { integer: true, placeholder: 'automatic' }),
        this.field('max harmonics', `${base}/max_harmonics`, { integer: true, placeholder: '10' }),
        this.field('grid samples', `${base}/samples`, { integer: true, placeholder: 'automatic' }),
        this.field('max iterations', `${base}/solver/max_iterations`, { integer: true, placeholder: '500' }),
        this.field('tolerance', `${base}/solver/tolerance`, { placeholder: '1e-8' }),
        this.field('time limit', `${base}/solver/time_limit`, { unit: 's', placeholder: '120' })));
  }

  renderOutput() {
    return this.section('Output',
      h('div', { class: 'row' },
        this.field('trajectory samples', '/output/samples', { integer: true, placeholder: '256' }),
        this.field('sweep points', '/output/sweep_points', { integer: true, placeholder: '64', help: 'points of the J(K) curve per joint' })));
  }
}
