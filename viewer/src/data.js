// The page's data (written by tools/cli/view_model.cpp, layout in tools/cli/view.hpp) turned into
// one flat list of items. Every item has an id ("c3", "p0", "o1", "u2") that all views use, so a
// highlight or a toggle is one id passed around, never a view-specific index.

/** Reads the JSON inlined in the page (a <script type="application/json">: no eval, no fetch). */
export function readData(doc = document) {
  const text = doc.getElementById('zt-data').textContent;
  return JSON.parse(text);
}

function flatTo2(flat) {
  const out = [];
  for (let i = 0; i + 1 < flat.length; i += 2) out.push([flat[i], flat[i + 1]]);
  return out;
}

/** Outline of a parameter box [x0,x1]x[y0,y1] as a closed polygon. */
function boxPolygon([x0, x1, y0, y1]) {
  return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
}

export function buildItems(data) {
  const items = [];
  data.curves.forEach((c, i) => items.push({
    id: `c${i}`, index: i, type: 'curve', kind: c.kind, pair: c.pair, closed: c.closed,
    tangential: c.tangential, ends: c.ends, length: c.length,
    vertices: c.xyz.length / 3, xyz: c.xyz, uv: flatTo2(c.uv), st: flatTo2(c.st),
  }));
  data.points.forEach((p, i) => items.push({
    id: `p${i}`, index: i, type: 'point', kind: 'point', pair: p.pair, closed: false,
    vertices: 1, length: 0, ends: [], xyz: p.xyz, uv: flatTo2(p.uv), st: flatTo2(p.st),
  }));
  data.overlaps.forEach((o, i) => items.push({
    id: `o${i}`, index: i, type: 'overlap', kind: 'overlap', pair: o.pair, closed: true,
    vertices: o.uv.length / 2, length: 0, ends: [], xyz: o.xyz, uv: flatTo2(o.uv), st: flatTo2(o.st),
  }));
  data.unresolved.forEach((u, i) => items.push({
    id: `u${i}`, index: i, type: 'unresolved', kind: 'unresolved', pair: u.pair, closed: true,
    vertices: 4, length: 0, ends: [], reason: u.reason, xyz: u.xyz, uv: boxPolygon(u.a), st: boxPolygon(u.b),
  }));
  return items;
}

/** The text of the info box: what a person asks about a curve first. */
export function describe(item, data) {
  const pair = data.pairs[item.pair];
  const status = pair ? pair.status : data.status;
  const lines = [];
  if (item.type === 'curve') {
    lines.push(`curve ${item.index}  (${item.kind === 'closed' ? 'closed loop' : `${item.kind}, ${item.closed ? 'closed loop' : 'open'}`})`);
    lines.push(`length    ${formatNumber(item.length)}`);
    lines.push(`vertices  ${item.vertices}`);
    lines.push(`ends      ${item.ends.length ? item.ends.join(', ') : item.closed ? '— (closed)' : 'not recorded in this file'}`);
  } else if (item.type === 'point') {
    lines.push(`isolated point ${item.index}`);
    lines.push(`at        ${item.xyz.map(formatNumber).join(', ')} (from origin)`);
    lines.push(`(u,v)     ${item.uv[0].map(formatNumber).join(', ')}`);
    lines.push(`(s,t)     ${item.st[0].map(formatNumber).join(', ')}`);
  } else if (item.type === 'overlap') {
    lines.push(`overlap region ${item.index}`);
    lines.push(`boundary  ${item.vertices} vertices`);
  } else {
    lines.push(`unresolved box pair ${item.index}`);
    lines.push(`reason    ${item.reason || '—'}`);
  }
  if (data.kind === 'scene' && pair) lines.push(`pair      ${pair.name}`);
  lines.push(`status    ${status}${data.status_reason ? ` (${data.status_reason})` : ''}`);
  return lines.join('\n');
}

export function formatNumber(x) {
  if (x === 0) return '0';
  const a = Math.abs(x);
  return a >= 1e4 || a < 1e-3 ? x.toExponential(4) : x.toPrecision(6).replace(/\.?0+$/, '');
}
