// One parameter plane (A's (u,v) or B's (s,t)) on a 2D canvas: the unit square, overlap regions
// filled, unresolved boxes outlined, curves and isolated points, the highlighted item on top.
// Paths are rebuilt in pixels only on resize; a highlight or toggle only repaints.
import { HIGHLIGHT, KIND_COLOURS } from './palette.js';
import { simplifyIndices } from './simplify.js';

const PICK_PIXELS = 6;
const MARGIN = 14;

export class Plane2D {
  /** `which` is 'uv' (patch A) or 'st' (patch B); `unitSquare`: a result's domain is [0,1]^2. */
  constructor(canvas, items, which, unitSquare) {
    this.canvas = canvas;
    this.items = items;
    this.which = which;
    this.unitSquare = unitSquare;
    this.highlighted = null;
    this.visible = new Set(items.map((it) => it.id));
    this.bounds = this.computeBounds();
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  /** [0,1]^2 for a result; for a batch scene (faces' own parameters) the extent of what is shown. */
  computeBounds() {
    let [x0, y0, x1, y1] = this.unitSquare ? [0, 0, 1, 1] : [Infinity, Infinity, -Infinity, -Infinity];
    for (const it of this.items) {
      if (!this.visible.has(it.id)) continue;
      for (const [x, y] of it[this.which]) {
        x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
      }
    }
    if (!(x0 <= x1)) [x0, y0, x1, y1] = [0, 0, 1, 1];
    const span = Math.max(x1 - x0, y1 - y0) || 1;
    return { x0, y0, span };
  }

  toPixel([x, y]) {
    const { x0, y0, span } = this.bounds;
    const size = Math.min(this.width, this.height) - 2 * MARGIN;
    return [MARGIN + ((x - x0) / span) * size, this.height - MARGIN - ((y - y0) / span) * size];
  }

  resize() {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    this.width = Math.max(this.canvas.clientWidth, 1);
    this.height = Math.max(this.canvas.clientHeight, 1);
    this.canvas.width = Math.round(this.width * dpr);
    this.canvas.height = Math.round(this.height * dpr);
    this.dpr = dpr;
    // Pixel polylines per item: used for drawing (Path2D) and for picking.
    this.pixels = new Map();
    this.paths = new Map();
    for (const it of this.items) {
      // Simplified to a quarter pixel: a canvas path of 100k points is slow to raster (and invisible).
      const full = it[this.which].map((p) => this.toPixel(p));
      const px = simplifyIndices(full.flat(), 0.25, 2).map((k) => full[k]);
      this.pixels.set(it.id, px);
      const path = new Path2D();
      px.forEach(([x, y], k) => (k ? path.lineTo(x, y) : path.moveTo(x, y)));
      if (it.closed && px.length > 2) path.closePath();
      this.paths.set(it.id, path);
    }
    this.draw();
  }

  setVisible(visible) {
    this.visible = visible;
    if (!this.unitSquare) {
      this.bounds = this.computeBounds();
      this.resize();
    } else {
      this.draw();
    }
  }

  setHighlight(id) {
    if (id === this.highlighted) return;
    this.highlighted = id;
    this.draw();
  }

  draw() {
    const ctx = this.canvas.getContext('2d');
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    ctx.clearRect(0, 0, this.width, this.height);
    // The domain: the unit square with quarter lines.
    ctx.lineWidth = 1;
    ctx.strokeStyle = '#ddd';
    for (let k = 1; k < 4; ++k) {
      const [ax, ay] = this.toPixel([k / 4, 0]); const [bx, by] = this.toPixel([k / 4, 1]);
      const [cx, cy] = this.toPixel([0, k / 4]); const [dx, dy] = this.toPixel([1, k / 4]);
      ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.moveTo(cx, cy); ctx.lineTo(dx, dy); ctx.stroke();
    }
    const [sx, sy] = this.toPixel([0, 1]); const [ex, ey] = this.toPixel([1, 0]);
    ctx.strokeStyle = '#555';
    ctx.strokeRect(sx, sy, ex - sx, ey - sy);

    for (const it of this.items) {
      if (!this.visible.has(it.id)) continue;
      this.drawItem(ctx, it, KIND_COLOURS[it.kind], 1.5);
    }
    const hot = this.highlighted && this.items.find((it) => it.id === this.highlighted);
    if (hot && this.visible.has(hot.id)) this.drawItem(ctx, hot, HIGHLIGHT, 4);
  }

  drawItem(ctx, it, colour, width) {
    if (it.type === 'point') {
      const [x, y] = this.pixels.get(it.id)[0];
      ctx.fillStyle = colour;
      ctx.beginPath(); ctx.arc(x, y, width + 2.5, 0, 2 * Math.PI); ctx.fill();
      return;
    }
    const path = this.paths.get(it.id);
    if (it.type === 'overlap') {
      ctx.fillStyle = colour + '55';
      ctx.fill(path);
    }
    ctx.setLineDash(it.type === 'unresolved' ? [4, 3] : []);
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.stroke(path);
    ctx.setLineDash([]);
  }

  /** The visible item nearest to the pointer within PICK_PIXELS, or null. */
  pick(clientX, clientY) {
    const rect = this.canvas.getBoundingClientRect();
    const x = clientX - rect.left;
    const y = clientY - rect.top;
    let best = null;
    let bestD = PICK_PIXELS;
    for (const it of this.items) {
      if (!this.visible.has(it.id)) continue;
      const px = this.pixels.get(it.id);
      const n = px.length;
      const segs = it.closed && n > 2 ? n : n - 1;
      let d = n === 1 ? Math.hypot(px[0][0] - x, px[0][1] - y) - 3 : Infinity;   // points: a little easier to hit
      for (let k = 0; k < segs; ++k) d = Math.min(d, segmentDistance(x, y, px[k], px[(k + 1) % n]));
      if (d < bestD) { bestD = d; best = it.id; }
    }
    return best;
  }

  /** Client coordinates of the item's middle vertex. */
  screenPoint(id) {
    const px = this.pixels.get(id);
    if (!px || !px.length) return null;
    const [x, y] = px[Math.floor(px.length / 2)];
    const rect = this.canvas.getBoundingClientRect();
    return { x: rect.left + x, y: rect.top + y };
  }
}

function segmentDistance(x, y, [ax, ay], [bx, by]) {
  const dx = bx - ax;
  const dy = by - ay;
  const len2 = dx * dx + dy * dy;
  const t = len2 > 0 ? Math.max(0, Math.min(1, ((x - ax) * dx + (y - ay) * dy) / len2)) : 0;
  return Math.hypot(ax + t * dx - x, ay + t * dy - y);
}
