// task_model.js: the task document the submit form edits, apart from its rendering: what kind
// of robot and trajectory a task has, its joints, and every edit the form makes (a field set or
// emptied, a link, waypoint or motor added or removed, a switch of robot or trajectory kind),
// each a function of the task object alone. No DOM and no fetch, so node tests it
// (tests/dashboard/task_model.test.mjs); task_form.js renders it and turns events into these
// calls. The model does not validate the task: the daemon does, and its 400 names the field.

import { getAt, setAt, removeAt, hasAt, parsePointer, toPointer, ptr } from './json_pointer.js';
import { urdfChain } from './urdf.js';

// What a new link, actuator joint or motor starts as: plausible values the user then edits.
export const DEFAULT_LINK = { length: 0.1, mass: 0.1, com: 0.05, inertia: 0.0001, damping: 0.01 };
export const DEFAULT_ACTUATOR_JOINT = { motor_inertia: 0.01, stiffness: { min: 0.01 } };
export const DEFAULT_MOTOR = { resistance: 1, torque_constant: 0.02, gear_ratio: 100, recovery: 0 };
export const DEFAULT_PRELOAD = { min: -3.2, max: 3.2 };

export const KINDS = ['fourier', 'samples', 'optimize'];
export const clone = (v) => (v === undefined ? undefined : JSON.parse(JSON.stringify(v)));

/** The trajectory kind of a task ('' when it has none or several). */
export function trajectoryKind(task) {
  const t = task && task.trajectory;
  if (!t || typeof t !== 'object') return '';
  const kinds = KINDS.filter((k) => Object.prototype.hasOwnProperty.call(t, k));
  return kinds.length === 1 ? kinds[0] : '';
}

/** True when the task's robot is a URDF chain ("urdf" or "urdf_file"), not a planar arm. */
export function isUrdfRobot(task) {
  const r = task && task.robot;
  return Boolean(r && typeof r === 'object' && !Array.isArray(r) &&
    (Object.prototype.hasOwnProperty.call(r, 'urdf') || Object.prototype.hasOwnProperty.call(r, 'urdf_file')));
}

// The last chain read (the form re-renders on every edit; the XML only changes on a load).
let chainCache = { key: null, chain: null };

/** The URDF chain of a task's robot (urdf.js urdfChain), or null for a planar arm. */
export function chainOf(task) {
  if (!isUrdfRobot(task)) return null;
  const r = task.robot;
  const text = typeof r.urdf === 'string' ? r.urdf : '';
  const root = typeof r.root === 'string' ? r.root : '';
  const tip = typeof r.tip === 'string' ? r.tip : '';
  const file = typeof r.urdf_file === 'string' ? r.urdf_file : '';
  const key = `${root}\u0000${tip}\u0000${file}\u0000${text}`;
  if (chainCache.key !== key) {
    let chain;
    try {
      chain = urdfChain(text, { root, tip });
    } catch (err) {
      chain = { ok: false, links: [], joints: [], error: `cannot read the URDF: ${err.message}` };
    }
    if (!text && file) {
      chain.error = `the URDF is named by "urdf_file" (${file}), which only the CLI reads: load the file here`;
    }
    chainCache = { key, chain };
  }
  return chainCache.chain;
}

/** The joint names of the task's robot (URDF: the chain's; planar: none), or null. */
export function jointNames(task) {
  const chain = chainOf(task);
  return chain && chain.ok ? chain.joints.map((j) => j.name) : null;
}

/** The number of joints: the URDF chain's (else its actuators'), or the planar arm's links. */
export function jointCount(task) {
  if (isUrdfRobot(task)) {
    const chain = chainOf(task);
    if (chain && chain.ok) return chain.joints.length;
    const joints = getAt(task, '/actuator/joints');
    return Array.isArray(joints) ? joints.length : 0;
  }
  const links = getAt(task, '/robot/links');
  return Array.isArray(links) ? links.length : 0;
}

/** One line on the task: its robot, actuator, trajectory kind and index. */
export function taskSummary(task) {
  if (!task || typeof task !== 'object') return '';
  let robot = null;
  if (isUrdfRobot(task)) {
    const chain = chainOf(task);
    robot = chain && chain.ok
      ? `URDF${chain.robotName ? ` "${chain.robotName}"` : ''}, ${chain.joints.length} joint${chain.joints.length === 1 ? '' : 's'}`
      : typeof task.robot.urdf === 'string' && task.robot.urdf !== ''
        ? `URDF${chain && chain.robotName ? ` "${chain.robotName}"` : ''} (${chain && chain.needsTip ? 'a tip is required' : 'no chain found'})`
        : 'URDF (not loaded)';
  } else {
    const links = task.robot && Array.isArray(task.robot.links) ? task.robot.links.length : 0;
    robot = links ? `${links} link${links === 1 ? '' : 's'}` : null;
  }
  const kind = task.trajectory && typeof task.trajectory === 'object' ? Object.keys(task.trajectory).join('+') : '';
  return [
    robot,
    task.actuator && typeof task.actuator.type === 'string' ? task.actuator.type.toUpperCase() : null,
    kind || null,
    task.index ? `for ${task.index}` : null,
  ].filter(Boolean).join(' · ');
}

/** Sizes every per-joint array of the task (actuators, trajectory, limits) to n joints. */
export function fitJoints(task, n) {
  if (!(n > 0)) return;
  const fit = (a, make) => {
    if (!Array.isArray(a)) return;
    while (a.length > n) a.pop();
    while (a.length < n) a.push(make(a));
  };
  if (!Array.isArray(getAt(task, '/actuator/joints'))) setAt(task, '/actuator/joints', []);
  fit(task.actuator.joints, (a) => clone(a[a.length - 1]) || clone(DEFAULT_ACTUATOR_JOINT));
  const kind = trajectoryKind(task);
  const traj = kind ? task.trajectory[kind] : null;
  if (!traj || typeof traj !== 'object') return;
  if (kind === 'fourier') fit(traj.joints, () => ({ offset: 0, cos: [0], sin: [0] }));
  if (kind === 'samples') fit(traj.q, (a) => clone(a[a.length - 1]) || [0, 0, 0]);
  if (kind === 'optimize') {
    for (const w of traj.waypoints || []) if (w && Array.isArray(w.q)) fit(w.q, () => 0);
    fit(traj.joint_limits, (a) => clone(a[a.length - 1]) || {});
    fit(traj.torque_limit, () => null);
    fit(traj.speed_limit, () => null);
  }
}

/** Cartesian waypoints in the robot's kind: [x, y, z] for a URDF chain, [x, y] (+ elbow) planar. */
export function adaptPoints(task) {
  const kind = trajectoryKind(task);
  if (kind !== 'optimize') return;
  const urdf = isUrdfRobot(task);
  for (const w of task.trajectory.optimize.waypoints || []) {
    if (!w || !Array.isArray(w.point)) continue;
    if (urdf) {
      while (w.point.length < 3) w.point.push(0);
      delete w.elbow;
    } else if (w.point.length > 2) {
      w.point.length = 2;
    }
  }
}

/** The robot with `urdf` text in place of `urdf_file` (same member order). */
export function withUrdfText(robot, text) {
  const out = {};
  let placed = false;
  for (const [k, v] of Object.entries(robot || {})) {
    if (k === 'urdf_file' || k === 'urdf') {
      if (!placed) out.urdf = text;
      placed = true;
    } else {
      out[k] = v;
    }
  }
  if (!placed) out.urdf = text;
  return out;
}

/** A fresh trajectory of `kind` for n joints and period T. */
export function defaultTrajectory(kind, n, period) {
  const T = typeof period === 'number' && period > 0 ? period : 2 * Math.PI;
  if (kind === 'fourier') {
    return { period: T, joints: Array.from({ length: n }, () => ({ offset: 0, cos: [0.5], sin: [0] })) };
  }
  if (kind === 'samples') {
    const N = 32;
    const row = Array.from({ length: N }, (_, k) => Number((0.5 * Math.cos((2 * Math.PI * k) / N)).toFixed(6)));
    return { period: T, q: Array.from({ length: n }, () => row.slice()) };
  }
  return {
    period: T,
    waypoints: [
      { time: 0, q: Array.from({ length: n }, () => 0), rest: true },
      { time: T / 2, q: Array.from({ length: n }, () => 0.5), rest: true },
    ],
  };
}

/**
 * The value an input of `kind` ('bool', 'number', 'list', other: text) writes, from its `text`
 * (or `checked`): {value}, {remove: true} when emptied, or null while it is mid-typing ("1e").
 */
export function inputValue(kind, { text = '', checked = false } = {}) {
  if (kind === 'bool') return { value: checked };
  if (kind === 'number') {
    if (text.trim() === '') return { remove: true };
    const value = Number(text);
    return Number.isFinite(value) ? { value } : null;
  }
  if (kind === 'list') {
    const parts = text.split(/[\s,;]+/).filter((s) => s !== '');
    if (!parts.length) return { remove: true };
    return { value: parts.map((s) => (Number.isFinite(Number(s)) ? Number(s) : s)) };
  }
  return text === '' ? { remove: true } : { value: text };
}

/**
 * The JSON editor's text as a task: {task}, or {error, message} when it does not parse or is not
 * an object (`error` what the form keeps, `message` what it shows).
 */
export function parseTaskText(text) {
  let parsed;
  try {
    parsed = JSON.parse(text);
  } catch (err) {
    return { error: err.message, message: `The JSON does not parse: ${err.message}` };
  }
  if (parsed === null || typeof parsed !== 'object' || Array.isArray(parsed)) {
    return { error: 'not an object', message: 'A task is a JSON object ({...}).' };
  }
  return { task: parsed };
}

/**
 * Sets the value at `path`. `init` {at, count, make}: the array `path` is an element of, made
 * with `count` elements by `make` first when it is not there (an optional per-joint list).
 */
export function setValueAt(task, path, value, { init } = {}) {
  if (init && !Array.isArray(getAt(task, init.at))) {
    setAt(task, init.at, Array.from({ length: init.count }, init.make));
  }
  setAt(task, path, value);
}

/**
 * Removes the value at `path` (an emptied input): an array element becomes null (it keeps its
 * place), a member goes and so do the objects it leaves empty. `prune`: a list removed when
 * nothing is left in it but nulls and empty objects.
 */
export function removeValueAt(task, path, { prune } = {}) {
  const tokens = parsePointer(path);
  const parent = getAt(task, toPointer(tokens.slice(0, -1)));
  if (Array.isArray(parent)) {
    if (hasAt(task, path)) setAt(task, path, null);
  } else {
    removeAt(task, path);
    // empty objects on the way up go too (an optional block left with nothing in it)
    for (let depth = tokens.length - 1; depth > 0; --depth) {
      const at = toPointer(tokens.slice(0, depth));
      const node = getAt(task, at);
      const up = getAt(task, toPointer(tokens.slice(0, depth - 1)));
      if (Array.isArray(up) || !node || typeof node !== 'object' || Array.isArray(node) || Object.keys(node).length) break;
      removeAt(task, at);
    }
  }
  if (prune) {
    const list = getAt(task, prune);
    const empty = (v) => v === null || (typeof v === 'object' && !Array.isArray(v) && !Object.keys(v).length);
    if (Array.isArray(list) && list.every(empty)) removeAt(task, prune);
  }
}

/** Gives every actuator joint a preload range for a PEA, and takes it away for an SEA. */
export function adaptActuator(task) {
  const type = getAt(task, '/actuator/type');
  const joints = getAt(task, '/actuator/joints');
  if (!Array.isArray(joints)) return;
  for (const j of joints) {
    if (!j || typeof j !== 'object') continue;
    if (type === 'pea' && !j.preload) j.preload = clone(DEFAULT_PRELOAD);
    if (type === 'sea') delete j.preload;
  }
}

/** Sizes the per-joint rows to the URDF's chain, when it reads. */
export function fitToUrdf(task) {
  const chain = chainOf(task);
  if (chain && chain.ok) fitJoints(task, chain.joints.length);
}

/**
 * Puts URDF `text` (a file loaded) in the task's robot, in place of its urdf or urdf_file; a
 * root or tip the new URDF does not have goes (the daemon would only refuse it).
 */
export function loadUrdfText(task, text) {
  const robot = withUrdfText(isUrdfRobot(task) ? task.robot : {}, text);
  task.robot = robot;
  const chain = chainOf(task);
  const links = new Set((chain && chain.links) || []);
  for (const key of ['root', 'tip']) if (typeof robot[key] === 'string' && !links.has(robot[key])) delete robot[key];
  fitToUrdf(task);
  adaptPoints(task);
}

/** A fresh robot of `kind` ('urdf': no URDF yet; 'planar': `count` default links). */
export function defaultRobot(kind, count) {
  if (kind === 'urdf') return { urdf: '' };
  return { plane: 'horizontal', links: Array.from({ length: Math.max(1, count) }, () => clone(DEFAULT_LINK)) };
}

/** Makes `robot` (planar or URDF) the task's robot and fits the joints and waypoints to it. */
export function useRobot(task, robot) {
  task.robot = clone(robot);
  if (isUrdfRobot(task)) fitToUrdf(task);
  else fitJoints(task, task.robot.links.length);
  adaptPoints(task);
}

/**
 * The trajectory to switch to: `stashed` (the one of that kind used before) or a default, with
 * the current `period` kept when it is a number.
 */
export function nextTrajectory(kind, { stashed, joints, period } = {}) {
  if (!KINDS.includes(kind)) throw new Error(`not a trajectory kind: ${kind} (one of ${KINDS.join(', ')})`);
  const next = stashed ? clone(stashed) : defaultTrajectory(kind, joints, period);
  if (typeof period === 'number') next.period = period;
  return next;
}

/** Appends a link (a copy of the last) and sizes the per-joint arrays to it. */
export function addLink(task) {
  if (!Array.isArray(getAt(task, '/robot/links'))) setAt(task, '/robot/links', []);
  const L = task.robot.links;
  L.push(clone(L[L.length - 1]) || clone(DEFAULT_LINK));
  fitJoints(task, L.length);
}

/** Removes link i, and joint i of the actuators and the trajectory. */
export function removeLink(task, i) {
  const drop = (a) => {
    if (Array.isArray(a) && a.length > i) a.splice(i, 1);
  };
  drop(getAt(task, '/robot/links'));
  drop(getAt(task, '/actuator/joints'));
  const kind = trajectoryKind(task);
  const traj = kind ? task.trajectory[kind] : null;
  if (!traj) return;
  if (kind === 'fourier') drop(traj.joints);
  if (kind === 'samples') drop(traj.q);
  if (kind === 'optimize') {
    for (const w of traj.waypoints || []) drop(w.q);
    drop(traj.joint_limits);
    drop(traj.torque_limit);
    drop(traj.speed_limit);
  }
}

// The optimize trajectory, for the waypoint edits (which only its form shows).
function optimizeOf(task) {
  const traj = trajectoryKind(task) === 'optimize' ? task.trajectory.optimize : null;
  if (!traj || typeof traj !== 'object') throw new Error('the task has no /trajectory/optimize to edit waypoints of');
  return traj;
}

function waypointOf(task, i) {
  const w = (optimizeOf(task).waypoints || [])[i];
  if (!w || typeof w !== 'object') throw new Error(`/trajectory/optimize/waypoints/${i} is not a waypoint`);
  return w;
}

/** Appends a waypoint: a copy of the last, halfway from it to the period's end. */
export function addWaypoint(task) {
  const traj = optimizeOf(task);
  const wps = traj.waypoints || (traj.waypoints = []);
  const last = wps[wps.length - 1];
  const w = last ? clone(last) : { time: 0, q: Array.from({ length: jointCount(task) }, () => 0) };
  const T = typeof traj.period === 'number' ? traj.period : 1;
  if (last && typeof last.time === 'number') w.time = Number(((last.time + T) / 2).toPrecision(6));
  wps.push(w);
}

export function removeWaypoint(task, i) {
  optimizeOf(task).waypoints.splice(i, 1);
}

/** Waypoint i given by its end-effector point ([x, y, z] URDF, [x, y] + elbow planar 2R). */
export function waypointToPoint(task, i) {
  const w = waypointOf(task, i);
  delete w.q;
  if (isUrdfRobot(task)) {
    w.point = [0, 0, 0];
  } else {
    w.point = [0, 0];
    if (jointCount(task) === 2) w.elbow = 'up';
  }
}

/** Waypoint i given by its joint angles. */
export function waypointToQ(task, i) {
  const w = waypointOf(task, i);
  delete w.point;
  delete w.elbow;
  w.q = Array.from({ length: jointCount(task) }, () => 0);
}

function actuatorJointOf(task, i) {
  const j = getAt(task, ptr('/actuator/joints', i));
  if (!j || typeof j !== 'object') throw new Error(`/actuator/joints/${i} is not an actuator joint`);
  return j;
}

export function addMotor(task, i) {
  actuatorJointOf(task, i).motor = clone(DEFAULT_MOTOR);
}

export function removeMotor(task, i) {
  delete actuatorJointOf(task, i).motor;
}
