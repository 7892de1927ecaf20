// Douglas-Peucker on a flat [x,y,z,...] polyline: the vertices to DRAW in 3D. A certified curve
// carries far more vertices than a screen needs (the tolerance is 1e-6, a pixel is ~1e-3 of the
// model); drawing a few percent of them keeps a 64-loop result smooth in software rendering.
// Counts, lengths and the highlighted curve always use every vertex.

/** Indices (vertex numbers) of the kept vertices, in order; the ends are always kept.
 * `dim` is 3 for [x,y,z,...] or 2 for [x,y,...] (the parameter planes, in pixels). */
export function simplifyIndices(xyz, tolerance, dim = 3) {
  const n = xyz.length / dim;
  if (n <= 2) return Array.from({ length: n }, (_, i) => i);
  const keep = new Uint8Array(n);
  keep[0] = keep[n - 1] = 1;
  const tol2 = tolerance * tolerance;
  const stack = [[0, n - 1]];
  while (stack.length) {
    const [a, b] = stack.pop();
    let worst = -1;
    let worstD = tol2;
    for (let i = a + 1; i < b; ++i) {
      const d = dim === 3 ? distanceToSegmentSq(xyz, i, a, b) : distanceToSegmentSq2(xyz, i, a, b);
      if (d > worstD) { worstD = d; worst = i; }
    }
    if (worst >= 0) {
      keep[worst] = 1;
      stack.push([a, worst], [worst, b]);
    }
  }
  const out = [];
  for (let i = 0; i < n; ++i) if (keep[i]) out.push(i);
  return out;
}

function distanceToSegmentSq(p, i, a, b) {
  const ax = p[3 * a], ay = p[3 * a + 1], az = p[3 * a + 2];
  const dx = p[3 * b] - ax, dy = p[3 * b + 1] - ay, dz = p[3 * b + 2] - az;
  const px = p[3 * i] - ax, py = p[3 * i + 1] - ay, pz = p[3 * i + 2] - az;
  const len2 = dx * dx + dy * dy + dz * dz;
  const t = len2 > 0 ? Math.max(0, Math.min(1, (px * dx + py * dy + pz * dz) / len2)) : 0;
  const ex = px - t * dx, ey = py - t * dy, ez = pz - t * dz;
  return ex * ex + ey * ey + ez * ez;
}

function distanceToSegmentSq2(p, i, a, b) {
  const ax = p[2 * a], ay = p[2 * a + 1];
  const dx = p[2 * b] - ax, dy = p[2 * b + 1] - ay;
  const px = p[2 * i] - ax, py = p[2 * i + 1] - ay;
  const len2 = dx * dx + dy * dy;
  const t = len2 > 0 ? Math.max(0, Math.min(1, (px * dx + py * dy) / len2)) : 0;
  const ex = px - t * dx, ey = py - t * dy;
  return ex * ex + ey * ey;
}
