// The dashboard's task model (server/dashboard/src/assets/task_model.js) under node's own test
// runner: `node --test tests/dashboard/task_model.test.mjs` (ctest: dashboard_task_model). Node
// has no DOMParser, so a URDF text reads here as "cannot parse XML": the chain's own reading is
// urdf.js's, and the browser scenarios (SubmitUrdfThroughTheForm) cover it with Chromium's.
import { test } from 'node:test';
import assert from 'node:assert/strict';

import {
  KINDS, DEFAULT_LINK, DEFAULT_ACTUATOR_JOINT, DEFAULT_MOTOR, DEFAULT_PRELOAD, clone, trajectoryKind, isUrdfRobot, chainOf,
  jointNames, jointCount, taskSummary, fitJoints, adaptPoints, withUrdfText, defaultTrajectory,
  inputValue, parseTaskText, setValueAt, removeValueAt, adaptActuator, fitToUrdf, loadUrdfText,
  defaultRobot, useRobot, nextTrajectory, addLink, removeLink, addWaypoint, removeWaypoint,
  waypointToPoint, waypointToQ, addMotor, removeMotor,
} from '../../server/dashboard/src/assets/task_model.js';

const link = (length) => ({ length, mass: 1, com: length / 2, inertia: 0.01, damping: 0 });

/** A planar arm of n links, SEA, with a trajectory of `kind`. */
function planarTask(n, kind = 'fourier') {
  return {
    robot: { plane: 'horizontal', links: Array.from({ length: n }, (_, j) => link(0.1 * (j + 1))) },
    actuator: { type: 'sea', joints: Array.from({ length: n }, () => ({ motor_inertia: 0.02, stiffness: { min: 0 } })) },
    trajectory: { [kind]: defaultTrajectory(kind, n, 2) },
  };
}

test('clone is a deep copy, and leaves undefined alone', () => {
  const a = { x: [1, { y: 2 }] };
  const b = clone(a);
  assert.deepEqual(b, a);
  b.x[1].y = 3;
  assert.equal(a.x[1].y, 2);
  assert.equal(clone(undefined), undefined);
});

test('trajectoryKind names the one kind, else is empty', () => {
  for (const kind of KINDS) assert.equal(trajectoryKind({ trajectory: { [kind]: {} } }), kind);
  assert.equal(trajectoryKind({ trajectory: { fourier: {}, samples: {} } }), '');
  assert.equal(trajectoryKind({ trajectory: { splines: {} } }), '');
  assert.equal(trajectoryKind({ trajectory: 'fourier' }), '');
  assert.equal(trajectoryKind({}), '');
  assert.equal(trajectoryKind(null), '');
});

test('isUrdfRobot: "urdf" or "urdf_file" in an object robot', () => {
  assert.equal(isUrdfRobot({ robot: { urdf: '' } }), true);
  assert.equal(isUrdfRobot({ robot: { urdf_file: 'robots/ur5.urdf' } }), true);
  assert.equal(isUrdfRobot(planarTask(2)), false);
  assert.equal(isUrdfRobot({ robot: ['urdf'] }), false);
  assert.equal(isUrdfRobot({ robot: 'urdf' }), false);
  assert.equal(isUrdfRobot({}), false);
  assert.equal(isUrdfRobot(undefined), false);
});

test('chainOf: null for a planar arm, an error saying why for a URDF it cannot read', () => {
  assert.equal(chainOf(planarTask(2)), null);
  const empty = chainOf({ robot: { urdf: '' } });
  assert.equal(empty.ok, false);
  assert.equal(empty.error, 'no URDF loaded');
  const byFile = chainOf({ robot: { urdf_file: 'robots/ur5.urdf' } });
  assert.equal(byFile.ok, false);
  assert.match(byFile.error, /"urdf_file" \(robots\/ur5\.urdf\), which only the CLI reads/);
  const text = chainOf({ robot: { urdf: '<robot name="r"/>' } });
  assert.equal(text.ok, false);
  assert.equal(text.error, 'this browser cannot parse XML');
});

test('chainOf reads the URDF once while robot text, root, tip and file stay the same', () => {
  const task = { robot: { urdf: '<robot name="r"/>', root: 'base' } };
  const first = chainOf(task);
  assert.equal(chainOf({ robot: { urdf: '<robot name="r"/>', root: 'base' } }), first);
  assert.notEqual(chainOf({ robot: { urdf: '<robot name="r"/>', root: 'base', tip: 'tool' } }), first);
});

test('jointNames: none for a planar arm or a chain that does not read', () => {
  assert.equal(jointNames(planarTask(2)), null);
  assert.equal(jointNames({ robot: { urdf: '' } }), null);
});

test('jointCount: the links of a planar arm, the actuators of an unread URDF, else 0', () => {
  assert.equal(jointCount(planarTask(3)), 3);
  assert.equal(jointCount({ robot: { urdf: '' }, actuator: { joints: [{}, {}] } }), 2);
  assert.equal(jointCount({ robot: { urdf: '' } }), 0);
  assert.equal(jointCount({ robot: { links: 'two' } }), 0);
  assert.equal(jointCount({}), 0);
});

test('taskSummary: robot, actuator, trajectory and index in one line', () => {
  const task = planarTask(2, 'optimize');
  task.index = 'J2';
  assert.equal(taskSummary(task), '2 links · SEA · optimize · for J2');
  assert.equal(taskSummary({ robot: { links: [link(1)] } }), '1 link');
  assert.equal(taskSummary({ robot: { urdf: '' }, actuator: { type: 'pea' } }), 'URDF (not loaded) · PEA');
  assert.equal(taskSummary({ robot: { urdf: '<robot/>' } }), 'URDF (no chain found)');
  assert.equal(taskSummary({ trajectory: { fourier: {}, samples: {} } }), 'fourier+samples');
  assert.equal(taskSummary({}), '');
  assert.equal(taskSummary(null), '');
  assert.equal(taskSummary('task'), '');
});

test('fitJoints sizes actuators and a fourier trajectory, copying the last joint', () => {
  const task = planarTask(2, 'fourier');
  task.actuator.joints[1].stiffness.min = 7;
  fitJoints(task, 4);
  assert.equal(task.actuator.joints.length, 4);
  assert.deepEqual(task.actuator.joints[3], { motor_inertia: 0.02, stiffness: { min: 7 } });
  assert.notEqual(task.actuator.joints[3], task.actuator.joints[1]);
  assert.deepEqual(task.trajectory.fourier.joints[3], { offset: 0, cos: [0], sin: [0] });
  fitJoints(task, 1);
  assert.equal(task.actuator.joints.length, 1);
  assert.equal(task.trajectory.fourier.joints.length, 1);
});

test('fitJoints makes the actuator joints when there are none, and ignores n <= 0', () => {
  const task = {};
  fitJoints(task, 2);
  assert.deepEqual(task.actuator.joints, [DEFAULT_ACTUATOR_JOINT, DEFAULT_ACTUATOR_JOINT]);
  assert.notEqual(task.actuator.joints[0], DEFAULT_ACTUATOR_JOINT);
  fitJoints(task, 0);
  fitJoints(task, NaN);
  assert.equal(task.actuator.joints.length, 2);
});

test('fitJoints sizes samples rows and every per-joint list of optimize', () => {
  const samples = planarTask(1, 'samples');
  fitJoints(samples, 2);
  // a copy through JSON, as the task itself goes (-0 becomes 0)
  assert.equal(JSON.stringify(samples.trajectory.samples.q[1]), JSON.stringify(samples.trajectory.samples.q[0]));
  assert.notEqual(samples.trajectory.samples.q[1], samples.trajectory.samples.q[0]);

  const task = planarTask(2, 'optimize');
  const opt = task.trajectory.optimize;
  opt.joint_limits = [{ min: -1 }, { min: -2 }];
  opt.torque_limit = [5, 6];
  opt.speed_limit = [1, 2];
  fitJoints(task, 3);
  for (const w of opt.waypoints) assert.equal(w.q.length, 3);
  assert.deepEqual(opt.joint_limits, [{ min: -1 }, { min: -2 }, { min: -2 }]);
  assert.deepEqual(opt.torque_limit, [5, 6, null]);
  assert.deepEqual(opt.speed_limit, [1, 2, null]);
});

test('adaptPoints: [x, y, z] and no elbow for a URDF chain, [x, y] for a planar arm', () => {
  const urdf = { robot: { urdf: '' }, trajectory: { optimize: { waypoints: [{ point: [1], elbow: 'up' }, { q: [0] }] } } };
  adaptPoints(urdf);
  assert.deepEqual(urdf.trajectory.optimize.waypoints, [{ point: [1, 0, 0] }, { q: [0] }]);
  const planar = { robot: { links: [] }, trajectory: { optimize: { waypoints: [{ point: [1, 2, 3], elbow: 'down' }] } } };
  adaptPoints(planar);
  assert.deepEqual(planar.trajectory.optimize.waypoints, [{ point: [1, 2], elbow: 'down' }]);
  const fourier = { robot: { urdf: '' }, trajectory: { fourier: { waypoints: [{ point: [1] }] } } };
  adaptPoints(fourier);
  assert.deepEqual(fourier.trajectory.fourier.waypoints, [{ point: [1] }]);
});

test('withUrdfText puts the text where urdf_file or urdf was, keeping the member order', () => {
  assert.deepEqual(Object.entries(withUrdfText({ tip: 't', urdf_file: 'a.urdf', root: 'r' }, 'X')),
    [['tip', 't'], ['urdf', 'X'], ['root', 'r']]);
  assert.deepEqual(withUrdfText({ urdf: 'old', urdf_file: 'a.urdf' }, 'X'), { urdf: 'X' });
  assert.deepEqual(withUrdfText({ gravity: [0, 0, -1] }, 'X'), { gravity: [0, 0, -1], urdf: 'X' });
  assert.deepEqual(withUrdfText(null, 'X'), { urdf: 'X' });
});

test('defaultTrajectory of each kind, for n joints and the period (2π when it is not one)', () => {
  const fourier = defaultTrajectory('fourier', 2, 3);
  assert.deepEqual(fourier, { period: 3, joints: [{ offset: 0, cos: [0.5], sin: [0] }, { offset: 0, cos: [0.5], sin: [0] }] });
  const samples = defaultTrajectory('samples', 2, -1);
  assert.equal(samples.period, 2 * Math.PI);
  assert.equal(samples.q.length, 2);
  assert.equal(samples.q[0].length, 32);
  assert.equal(samples.q[0][0], 0.5);
  assert.equal(samples.q[0][8], 0);
  assert.notEqual(samples.q[0], samples.q[1]);
  assert.deepEqual(defaultTrajectory('optimize', 1, 4), {
    period: 4,
    waypoints: [{ time: 0, q: [0], rest: true }, { time: 2, q: [0.5], rest: true }],
  });
  assert.equal(defaultTrajectory('fourier', 1, '2').period, 2 * Math.PI);
});

test('inputValue: what an input writes, removes, or waits for', () => {
  assert.deepEqual(inputValue('bool', { checked: true }), { value: true });
  assert.deepEqual(inputValue('bool', {}), { value: false });
  assert.deepEqual(inputValue('number', { text: '1.5e-3' }), { value: 0.0015 });
  assert.deepEqual(inputValue('number', { text: '  ' }), { remove: true });
  assert.equal(inputValue('number', { text: '1e' }), null);
  assert.equal(inputValue('number', { text: 'Infinity' }), null);
  assert.deepEqual(inputValue('list', { text: '0.05, 0.1;2 x' }), { value: [0.05, 0.1, 2, 'x'] });
  assert.deepEqual(inputValue('list', { text: ' , ' }), { remove: true });
  assert.deepEqual(inputValue('text', { text: ' J1 ' }), { value: ' J1 ' });
  assert.deepEqual(inputValue('select', { text: '' }), { remove: true });
});

test('parseTaskText: a task object, or why the text is none', () => {
  assert.deepEqual(parseTaskText('{"index": "J1"}'), { task: { index: 'J1' } });
  const broken = parseTaskText('{"index": ');
  assert.ok(broken.error);
  assert.equal(broken.task, undefined);
  assert.equal(broken.message, `The JSON does not parse: ${broken.error}`);
  for (const text of ['[]', 'null', '3', '"task"']) {
    assert.deepEqual(parseTaskText(text), { error: 'not an object', message: 'A task is a JSON object ({...}).' }, text);
  }
});

test('setValueAt sets, making the optional per-joint list first when asked', () => {
  const task = {};
  setValueAt(task, '/output/samples', 128);
  assert.deepEqual(task, { output: { samples: 128 } });
  const init = { at: '/trajectory/optimize/torque_limit', count: 3, make: () => null };
  setValueAt(task, '/trajectory/optimize/torque_limit/1', 5, { init });
  assert.deepEqual(task.trajectory.optimize.torque_limit, [null, 5, null]);
  setValueAt(task, '/trajectory/optimize/torque_limit/2', 6, { init });
  assert.deepEqual(task.trajectory.optimize.torque_limit, [null, 5, 6]);
});

test('removeValueAt: an array element becomes null, a member goes with the objects it empties', () => {
  const task = { actuator: { joints: [{ stiffness: { max: 2 } }, { stiffness: { min: 1, max: 3 } }] }, output: { samples: 1 } };
  removeValueAt(task, '/actuator/joints/0/stiffness/max');
  assert.deepEqual(task.actuator.joints[0], {}, 'the empty stiffness goes, the joint keeps its place');
  removeValueAt(task, '/actuator/joints/1/stiffness/max');
  assert.deepEqual(task.actuator.joints[1], { stiffness: { min: 1 } });
  removeValueAt(task, '/output/samples');
  assert.equal('output' in task, false);
  const list = { robot: { gravity: [0, 0, -9.81] } };
  removeValueAt(list, '/robot/gravity/2');
  assert.deepEqual(list.robot.gravity, [0, 0, null]);
  removeValueAt(list, '/robot/gravity/7');
  assert.deepEqual(list.robot.gravity, [0, 0, null], 'no element past the end is made');
});

test('removeValueAt prunes a list left with only nulls and empty objects', () => {
  const task = { trajectory: { optimize: { joint_limits: [{ min: -1 }, {}], torque_limit: [null, 5] } } };
  const prune = '/trajectory/optimize/joint_limits';
  removeValueAt(task, '/trajectory/optimize/joint_limits/0/min', { prune });
  assert.equal('joint_limits' in task.trajectory.optimize, false);
  removeValueAt(task, '/trajectory/optimize/torque_limit/0', { prune: '/trajectory/optimize/torque_limit' });
  assert.deepEqual(task.trajectory.optimize.torque_limit, [null, 5], 'a list with a value stays');
});

test('adaptActuator: a preload range for a PEA, none for an SEA', () => {
  const task = { actuator: { type: 'pea', joints: [{}, { preload: { min: 0, max: 1 } }, null] } };
  adaptActuator(task);
  assert.deepEqual(task.actuator.joints, [{ preload: DEFAULT_PRELOAD }, { preload: { min: 0, max: 1 } }, null]);
  assert.notEqual(task.actuator.joints[0].preload, DEFAULT_PRELOAD);
  task.actuator.type = 'sea';
  adaptActuator(task);
  assert.deepEqual(task.actuator.joints, [{}, {}, null]);
  const none = { actuator: { type: 'pea' } };
  adaptActuator(none);
  assert.deepEqual(none, { actuator: { type: 'pea' } });
});

test('fitToUrdf leaves a planar arm and an unread URDF as they are', () => {
  const planar = planarTask(2);
  planar.actuator.joints.pop();
  fitToUrdf(planar);
  assert.equal(planar.actuator.joints.length, 1);
  const urdf = { robot: { urdf: '' }, actuator: { joints: [{}] } };
  fitToUrdf(urdf);
  assert.deepEqual(urdf.actuator.joints, [{}]);
});

test('loadUrdfText replaces the robot of a planar arm or urdf_file, dropping unknown root and tip', () => {
  const planar = planarTask(2, 'optimize');
  planar.trajectory.optimize.waypoints[0] = { time: 0, point: [1, 2], elbow: 'up' };
  loadUrdfText(planar, '<robot name="r"/>');
  assert.deepEqual(planar.robot, { urdf: '<robot name="r"/>' });
  assert.deepEqual(planar.trajectory.optimize.waypoints[0], { time: 0, point: [1, 2, 0] });
  // without a parser the chain has no links, so neither name is one of the new URDF's
  const byFile = { robot: { urdf_file: 'a.urdf', root: 'base', tip: 'tool', gravity: [0, 0, -1] } };
  loadUrdfText(byFile, 'X');
  assert.deepEqual(byFile.robot, { urdf: 'X', gravity: [0, 0, -1] });
});

test('defaultRobot: an empty URDF, or a planar arm of at least one default link', () => {
  assert.deepEqual(defaultRobot('urdf', 3), { urdf: '' });
  assert.deepEqual(defaultRobot('planar', 0), { plane: 'horizontal', links: [DEFAULT_LINK] });
  const three = defaultRobot('planar', 3);
  assert.equal(three.links.length, 3);
  assert.notEqual(three.links[0], DEFAULT_LINK);
});

test('useRobot puts a copy of the robot in and fits the joints and points to it', () => {
  const task = { robot: { urdf: '' }, actuator: { joints: [{}] }, trajectory: { optimize: { waypoints: [{ point: [1, 2, 3] }] } } };
  const robot = defaultRobot('planar', 2);
  useRobot(task, robot);
  assert.deepEqual(task.robot, robot);
  assert.notEqual(task.robot, robot);
  assert.equal(task.actuator.joints.length, 2);
  assert.deepEqual(task.trajectory.optimize.waypoints[0].point, [1, 2]);
  useRobot(task, { urdf: '' });
  assert.deepEqual(task.robot, { urdf: '' });
  assert.deepEqual(task.trajectory.optimize.waypoints[0].point, [1, 2, 0]);
});

test('nextTrajectory: the stashed one or a default, keeping a numeric period', () => {
  const stashed = { period: 9, joints: [{ offset: 1, cos: [], sin: [] }] };
  const next = nextTrajectory('fourier', { stashed, joints: 1, period: 4 });
  assert.deepEqual(next, { period: 4, joints: [{ offset: 1, cos: [], sin: [] }] });
  assert.equal(stashed.period, 9, 'the stash is copied, not changed');
  assert.equal(nextTrajectory('fourier', { stashed, joints: 1 }).period, 9);
  assert.deepEqual(nextTrajectory('optimize', { joints: 2, period: 2 }), defaultTrajectory('optimize', 2, 2));
  assert.throws(() => nextTrajectory('splines', { joints: 1 }), /not a trajectory kind: splines \(one of fourier, samples, optimize\)/);
});

test('addLink copies the last link and sizes the joints, making the links when there are none', () => {
  const task = planarTask(2, 'fourier');
  addLink(task);
  assert.equal(task.robot.links.length, 3);
  assert.deepEqual(task.robot.links[2], task.robot.links[1]);
  assert.notEqual(task.robot.links[2], task.robot.links[1]);
  assert.equal(task.actuator.joints.length, 3);
  assert.equal(task.trajectory.fourier.joints.length, 3);
  const bare = {};
  addLink(bare);
  assert.deepEqual(bare.robot.links, [DEFAULT_LINK]);
  assert.equal(bare.actuator.joints.length, 1);
});

test('removeLink drops joint i everywhere, and nothing past the end', () => {
  const task = planarTask(3, 'optimize');
  const opt = task.trajectory.optimize;
  opt.joint_limits = [{ min: 0 }, { min: 1 }, { min: 2 }];
  opt.torque_limit = [0, 1, 2];
  opt.speed_limit = [0, 1, 2];
  opt.waypoints[0].q = [0, 1, 2];
  removeLink(task, 1);
  assert.deepEqual(task.robot.links.map((l) => l.length), [0.1, 0.30000000000000004]);
  assert.equal(task.actuator.joints.length, 2);
  assert.deepEqual(opt.waypoints[0].q, [0, 2]);
  assert.deepEqual(opt.joint_limits, [{ min: 0 }, { min: 2 }]);
  assert.deepEqual(opt.torque_limit, [0, 2]);
  assert.deepEqual(opt.speed_limit, [0, 2]);
  removeLink(task, 5);
  assert.equal(task.robot.links.length, 2);
  const samples = planarTask(2, 'samples');
  removeLink(samples, 0);
  assert.equal(samples.trajectory.samples.q.length, 1);
});

test('addWaypoint: a copy of the last, halfway to the period end; the first at t = 0', () => {
  const task = planarTask(2, 'optimize');
  task.trajectory.optimize.period = 3;
  addWaypoint(task); // the last is at t = 1
  assert.deepEqual(task.trajectory.optimize.waypoints[2], { time: 2, q: [0.5, 0.5], rest: true });
  const empty = planarTask(2, 'optimize');
  delete empty.trajectory.optimize.waypoints;
  addWaypoint(empty);
  assert.deepEqual(empty.trajectory.optimize.waypoints, [{ time: 0, q: [0, 0] }]);
});

test('the waypoint edits say when the task has no optimize trajectory or no such waypoint', () => {
  const fourier = planarTask(2, 'fourier');
  for (const edit of [() => addWaypoint(fourier), () => removeWaypoint(fourier, 0), () => waypointToQ(fourier, 0)]) {
    assert.throws(edit, /the task has no \/trajectory\/optimize to edit waypoints of/);
  }
  const task = planarTask(2, 'optimize');
  assert.throws(() => waypointToPoint(task, 2), /\/trajectory\/optimize\/waypoints\/2 is not a waypoint/);
  assert.throws(() => waypointToQ(task, NaN), /\/trajectory\/optimize\/waypoints\/NaN is not a waypoint/);
});

test('removeWaypoint removes waypoint i', () => {
  const task = planarTask(2, 'optimize');
  removeWaypoint(task, 0);
  assert.deepEqual(task.trajectory.optimize.waypoints, [{ time: 1, q: [0.5, 0.5], rest: true }]);
});

test('waypointToPoint: [x, y] with an elbow for a planar 2R, [x, y] for others, [x, y, z] for a URDF', () => {
  const twoR = planarTask(2, 'optimize');
  waypointToPoint(twoR, 0);
  assert.deepEqual(twoR.trajectory.optimize.waypoints[0], { time: 0, rest: true, point: [0, 0], elbow: 'up' });
  const threeR = planarTask(3, 'optimize');
  waypointToPoint(threeR, 1);
  assert.deepEqual(threeR.trajectory.optimize.waypoints[1], { time: 1, rest: true, point: [0, 0] });
  const urdf = { robot: { urdf: '' }, trajectory: { optimize: defaultTrajectory('optimize', 1, 2) } };
  waypointToPoint(urdf, 0);
  assert.deepEqual(urdf.trajectory.optimize.waypoints[0], { time: 0, rest: true, point: [0, 0, 0] });
});

test('waypointToQ gives waypoint i one zero angle per joint in place of its point', () => {
  const task = planarTask(2, 'optimize');
  task.trajectory.optimize.waypoints[1] = { time: 1, point: [0.1, 0.2], elbow: 'down' };
  waypointToQ(task, 1);
  assert.deepEqual(task.trajectory.optimize.waypoints[1], { time: 1, q: [0, 0] });
});

test('addMotor and removeMotor edit actuator joint i, naming it when it is none', () => {
  const task = planarTask(2);
  addMotor(task, 1);
  assert.deepEqual(task.actuator.joints[1].motor, DEFAULT_MOTOR);
  assert.notEqual(task.actuator.joints[1].motor, DEFAULT_MOTOR);
  removeMotor(task, 1);
  assert.equal('motor' in task.actuator.joints[1], false);
  assert.throws(() => addMotor(task, 5), /\/actuator\/joints\/5 is not an actuator joint/);
  assert.throws(() => removeMotor({}, 0), /\/actuator\/joints\/0 is not an actuator joint/);
});
