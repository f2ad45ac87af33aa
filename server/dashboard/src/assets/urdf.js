// urdf.js: what the submit form needs to know of a URDF before the daemon reads it: its links and
// the actuated joints on the path root → tip, with the daemon's rules (contract.md "Robot from
// URDF"): root defaults to the URDF's root link (the one that is no joint's child); without a
// tip the chain is followed down to its leaf, and a link with two children (fixed ones included)
// means the tree branches and a tip is required; the actuated joints are the non-fixed ones on
// the path, in parent → child order. Only the tree is read here (names, parent, child, type);
// the daemon checks everything else and its 400 names the element.
//
// Pure: the XML parser is passed in (the browser's DOMParser by default), so node can test it.

/**
 * Reads `text` (URDF XML). `root`, `tip`: link names or empty. Returns
 * {ok, robotName, links: [names], root, tip, joints: [{name, type}], error, needsTip}.
 * `ok` false: `error` says why (not XML, not a <robot>, no such link, the tree branches, ...).
 */
export function urdfChain(text, { root, tip } = {}, Parser = globalThis.DOMParser) {
  const out = { ok: false, robotName: '', links: [], root: '', tip: '', joints: [], error: '', needsTip: false };
  if (typeof text !== 'string' || text.trim() === '') {
    out.error = 'no URDF loaded';
    return out;
  }
  if (!Parser) {
    out.error = 'this browser cannot parse XML';
    return out;
  }
  const doc = new Parser().parseFromString(text, 'application/xml');
  const bad = doc.getElementsByTagName('parsererror');
  if (bad.length) {
    // Chromium puts the message in a <div> between two headings; Firefox gives it as text
    const detail = bad[0].getElementsByTagName('div')[0] || bad[0];
    const why = (detail.textContent || '').trim().split('\n').find((l) => l.trim()) || 'not well-formed';
    out.error = `the URDF is not well-formed XML: ${why.trim()}`;
    return out;
  }
  const robot = doc.documentElement;
  if (!robot || robot.nodeName !== 'robot') {
    out.error = `the document is a <${robot ? robot.nodeName : '?'}>, not a URDF <robot>`;
    return out;
  }
  out.robotName = robot.getAttribute('name') || '';
  const children = (el, tag) => [...el.childNodes].filter((c) => c.nodeType === 1 && c.nodeName === tag);
  const links = children(robot, 'link').map((l) => l.getAttribute('name') || '');
  out.links = links;
  const joints = children(robot, 'joint').map((j) => {
    const parent = children(j, 'parent')[0];
    const child = children(j, 'child')[0];
    return {
      name: j.getAttribute('name') || '',
      type: j.getAttribute('type') || '',
      parent: parent ? parent.getAttribute('link') || '' : '',
      child: child ? child.getAttribute('link') || '' : '',
    };
  });
  const known = new Set(links);
  if (!links.length) {
    out.error = 'the URDF has no <link>';
    return out;
  }
  const byChild = new Map(joints.map((j) => [j.child, j]));
  const childrenOf = new Map(links.map((l) => [l, []]));
  for (const j of joints) if (childrenOf.has(j.parent)) childrenOf.get(j.parent).push(j);

  let rootLink = root || '';
  if (rootLink) {
    if (!known.has(rootLink)) {
      out.error = `root: the URDF has no link "${rootLink}"`;
      return out;
    }
  } else {
    const roots = links.filter((l) => !byChild.has(l));
    if (roots.length !== 1) {
      out.error = roots.length ? `the URDF has ${roots.length} root links (${roots.join(', ')})` : 'the URDF has no root link (a loop)';
      return out;
    }
    [rootLink] = roots;
  }
  out.root = rootLink;

  let tipLink = tip || '';
  if (tipLink) {
    if (!known.has(tipLink)) {
      out.error = `tip: the URDF has no link "${tipLink}"`;
      return out;
    }
  } else {
    tipLink = rootLink;
    const seen = new Set([tipLink]);
    for (;;) {
      const below = childrenOf.get(tipLink) || [];
      if (!below.length) break;
      if (below.length > 1) {
        out.needsTip = true;
        out.error = `the tree below "${rootLink}" branches at link "${tipLink}" (children ${below.map((j) => `"${j.child}"`).join(', ')}): a tip is required`;
        return out;
      }
      tipLink = below[0].child;
      if (seen.has(tipLink)) {
        out.error = 'the URDF has a loop';
        return out;
      }
      seen.add(tipLink);
    }
  }
  out.tip = tipLink;

  const path = [];
  const seen = new Set();
  for (let l = tipLink; l !== rootLink;) {
    const j = byChild.get(l);
    if (!j || seen.has(l)) {
      out.error = `tip: link "${tipLink}" is not below the root link "${rootLink}"`;
      return out;
    }
    seen.add(l);
    path.push(j);
    l = j.parent;
  }
  path.reverse();
  out.joints = path.filter((j) => j.type !== 'fixed').map((j) => ({ name: j.name, type: j.type }));
  if (!out.joints.length) {
    out.error = `the chain "${rootLink}" → "${tipLink}" has no revolute or continuous joint: nothing to actuate`;
    return out;
  }
  const odd = out.joints.find((j) => j.type !== 'revolute' && j.type !== 'continuous');
  if (odd) {
    out.error = `joint "${odd.name}" on the chain is ${odd.type || 'of no type'}; only revolute and continuous joints can be actuated`;
    return out;
  }
  out.ok = true;
  return out;
}
