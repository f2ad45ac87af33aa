// views/drivers.js: the connected arms (#/drivers), from GET /v1/drivers, read again every
// 2 s: name, state, joints and actuator, the springs installed, and the running execution.

import { get } from '../api.js';
import { h, replaceChildren, card, muted, errorLine } from '../dom.js';
import * as fmt from '../format.js';

function springText(s) {
  if (!s || typeof s !== 'object') return fmt.DASH;
  if (s.rigid) return 'rigid';
  const k = fmt.stiffness(typeof s.stiffness === 'number' ? s.stiffness : null);
  return typeof s.preload === 'number' ? `${k} @ ${fmt.preload(s.preload)}` : k;
}

function executionLink(e) {
  if (e === null || e === undefined || e === '') return null;
  const eid = typeof e === 'object' ? e.id ?? e.execution : e;
  return h('a', { href: `#/executions/${encodeURIComponent(eid)}`, class: 'mono' }, String(eid));
}

export function mount(root, params, ctx) {
  const tbody = h('tbody');
  const table = h('table', { id: 'drivers-table', class: 'table' },
    h('thead', null, h('tr', null,
      h('th', null, 'arm'), h('th', null, 'state'), h('th', { class: 'num' }, 'joints'), h('th', null, 'actuator'),
      h('th', null, 'springs installed'), h('th', null, 'adjustable'), h('th', { class: 'num' }, 'tolerance'),
      h('th', null, 'software'), h('th', null, 'connected'), h('th', { class: 'num' }, 'executions'), h('th', null, 'running'))),
    tbody);
  const empty = muted('No arm driver is connected. Start one, e.g. springtune-sim-arm --server URL --name sim1 --arm TASK.json.', { hidden: true });
  const errorBox = h('div');
  const updated = h('span', { class: 'muted' });
  root.append(
    h('div', { class: 'page-head' }, h('h1', null, 'Drivers ', h('span', { class: 'subtitle' }, 'the connected arms')), h('div', { class: 'page-tools' }, updated)),
    card(null, { class: 'flush' }, errorBox, h('div', { class: 'table-wrap' }, table), empty));

  let failing = false;
  async function load() {
    try {
      const list = await get('/v1/drivers');
      const drivers = Array.isArray(list) ? list : [];
      replaceChildren(tbody, drivers.map((d) => h('tr', { dataset: { driver: d.name } },
        h('th', { scope: 'row', class: 'driver-name' }, d.name),
        h('td', { class: 'driver-state', dataset: { value: d.state || '' } }, h('span', { class: ['badge', `state-${d.state}`] }, d.state || '?')),
        h('td', { class: 'num' }, d.joints ?? fmt.DASH),
        h('td', null, d.actuator ? d.actuator.toUpperCase() : fmt.DASH),
        h('td', { class: 'driver-springs' }, Array.isArray(d.springs) ? d.springs.map((s, j) => h('div', null, `${j + 1}: ${springText(s)}`)) : fmt.DASH,
          d.spring_set ? h('div', { class: 'muted driver-spring-set' }, `set by the last run: ${d.spring_set}`) : null),
        h('td', null, d.adjustable_springs ? 'yes' : 'no'),
        h('td', { class: 'num' }, typeof d.spring_tolerance === 'number' ? fmt.percent(d.spring_tolerance, 0) : fmt.DASH),
        h('td', null, d.software || fmt.DASH),
        h('td', { title: fmt.time(d.connected_ms) }, fmt.ago(d.connected_ms)),
        h('td', { class: 'num' }, Array.isArray(d.executions) ? d.executions.length : d.executions ?? fmt.DASH),
        h('td', null, executionLink(d.execution) || fmt.DASH))));
      empty.hidden = drivers.length > 0;
      replaceChildren(errorBox);
      updated.textContent = `read ${fmt.time(Date.now()).slice(11)}`;
      failing = false;
    } catch (err) {
      replaceChildren(errorBox, errorLine(err));
      if (!failing) ctx.notify(err, { context: 'reading the arms' });
      failing = true;
    }
  }
  load();
  const timer = setInterval(load, 2000);
  return () => clearInterval(timer);
}
