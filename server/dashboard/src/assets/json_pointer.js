// json_pointer.js: RFC 6901 JSON pointers (the `path` of the API's errors, the `data-path` of
// the form's inputs): parse, build, get, set (making the containers on the way) and remove.

export function parsePointer(pointer) {
  if (pointer === '' || pointer === undefined || pointer === null) return [];
  if (pointer[0] !== '/') throw new Error(`not a JSON pointer: ${pointer}`);
  return pointer.slice(1).split('/').map((t) => t.replace(/~1/g, '/').replace(/~0/g, '~'));
}

export function toPointer(tokens) {
  return tokens.map((t) => `/${String(t).replace(/~/g, '~0').replace(/\//g, '~1')}`).join('');
}

/** Joins a pointer and more tokens: ptr('/robot/links', 1, 'mass'). */
export function ptr(base, ...tokens) {
  return base + toPointer(tokens);
}

const isIndex = (token) => /^(0|[1-9][0-9]*)$/.test(token);

export function getAt(doc, pointer) {
  let node = doc;
  for (const token of parsePointer(pointer)) {
    if (node === null || typeof node !== 'object') return undefined;
    node = Array.isArray(node) ? (isIndex(token) ? node[Number(token)] : undefined) : node[token];
  }
  return node;
}

export function hasAt(doc, pointer) {
  const tokens = parsePointer(pointer);
  if (!tokens.length) return true;
  const parent = getAt(doc, toPointer(tokens.slice(0, -1)));
  const last = tokens[tokens.length - 1];
  if (parent === null || typeof parent !== 'object') return false;
  return Array.isArray(parent) ? isIndex(last) && Number(last) < parent.length
    : Object.prototype.hasOwnProperty.call(parent, last);
}

/** Sets the value at `pointer`, making objects (or arrays, for an index token) on the way;
 *  array holes are filled with null. Returns the document (a new one only for pointer ''). */
export function setAt(doc, pointer, value) {
  const tokens = parsePointer(pointer);
  if (!tokens.length) return value;
  let node = doc;
  for (let i = 0; i < tokens.length; ++i) {
    const token = tokens[i];
    const last = i === tokens.length - 1;
    const key = Array.isArray(node) ? Number(token) : token;
    if (Array.isArray(node)) while (node.length < key) node.push(null);
    if (last) {
      node[key] = value;
    } else {
      if (node[key] === null || typeof node[key] !== 'object') node[key] = isIndex(tokens[i + 1]) ? [] : {};
      node = node[key];
    }
  }
  return doc;
}

/** Removes the member at `pointer` (an array element is spliced out). */
export function removeAt(doc, pointer) {
  const tokens = parsePointer(pointer);
  if (!tokens.length) return;
  const parent = getAt(doc, toPointer(tokens.slice(0, -1)));
  const last = tokens[tokens.length - 1];
  if (parent === null || typeof parent !== 'object') return;
  if (Array.isArray(parent)) {
    if (isIndex(last) && Number(last) < parent.length) parent.splice(Number(last), 1);
  } else {
    delete parent[last];
  }
}

/** True when `prefix` is `pointer` or one of its ancestors. */
export function isPrefix(prefix, pointer) {
  return pointer === prefix || pointer.startsWith(`${prefix}/`) || prefix === '';
}
