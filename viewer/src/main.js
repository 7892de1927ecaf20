// Entry point of the page: reads the inlined data, builds the three views and the panel, and keeps
// the one shared state — which items are visible and which one is highlighted — in step across
// them. window.__viewer exposes that state (and a frame-time probe) to the browser tests.
import { buildItems, describe, readData } from './data.js';
import { Panel } from './panel.js';
import { Plane2D } from './plane2d.js';
import { View3D } from './view3d.js';

function start() {
  const data = readData();
  const items = buildItems(data);
  const byId = new Map(items.map((it) => [it.id, it]));
  document.title = `zonotrace view · ${data.source}`;
  document.getElementById('source').textContent = data.source;
  const nCurves = data.curves.length;
  document.getElementById('summary').textContent =
    `${data.status} · ${nCurves} curve${nCurves === 1 ? '' : 's'} · ${data.points.length} point(s)` +
    (data.overlaps.length ? ` · ${data.overlaps.length} overlap(s)` : '') +
    (data.unresolved.length ? ` · ${data.unresolved.length} unresolved` : '') +
    (data.kind === 'scene' ? ` · ${data.pairs.length} face pairs` : '');

  const view3d = new View3D(document.getElementById('view3d'), data, items);
  const unit = data.kind !== 'scene';
  const planeA = new Plane2D(document.getElementById('plane-a'), items, 'uv', unit);
  const planeB = new Plane2D(document.getElementById('plane-b'), items, 'st', unit);
  const views = { view3d, planeA, planeB };

  // A click pins a highlight; hovering shows another one until the pointer leaves it.
  let pinned = null;
  let visible = new Set(items.map((it) => it.id));
  let surfacesOn = true;
  let pairFilter = -1;

  const panel = new Panel(document, data, items, {
    onToggle: (id, on) => { if (on) visible.add(id); else visible.delete(id); setVisible(visible); },
    onToggleAll: (on) => setVisible(new Set(on ? items.filter(inPair).map((it) => it.id) : [])),
    onHover: (id) => highlight(id ?? pinned),
    onPick: (id) => { pinned = pinned === id ? null : id; highlight(pinned); },
    onPair: (pair) => {
      pairFilter = pair;
      setVisible(new Set(items.filter(inPair).map((it) => it.id)));
      applySurfaces();
      view3d.fit();
    },
  });

  function inPair(it) {
    return pairFilter < 0 || it.pair === pairFilter;
  }

  function highlight(id) {
    for (const v of Object.values(views)) v.setHighlight(id);
    panel.setHighlight(id);
    panel.setInfo(id ? describe(byId.get(id), data) : 'Hover or click a curve.');
    document.body.dataset.highlight = id ?? '';
  }

  function setVisible(set) {
    visible = set;
    for (const v of Object.values(views)) v.setVisible(visible);
    panel.setVisible(visible);
  }

  // For a batch scene with one pair isolated, only that pair's two faces stay drawn.
  function applySurfaces() {
    let groups = null;
    if (pairFilter >= 0 && data.kind === 'scene') {
      const p = data.pairs[pairFilter];
      const models = [...new Set(data.surfaces.map((s) => s.group))];
      groups = new Set([`${models[0]}:${p.face_a}`, `${models[models.length > 1 ? 1 : 0]}:${p.face_b}`]);
    }
    view3d.setSurfacesVisible(surfacesOn, groups);
  }

  // Pointer: each view picks in its own space; the same id then goes to all three.
  for (const v of Object.values(views)) {
    const el = v === view3d ? view3d.renderer.domElement : v.canvas;
    let queued = null;
    el.addEventListener('pointermove', (e) => {
      // One pick per frame at most: picking scans every segment, pointer events come faster.
      if (queued) { queued = e; return; }
      queued = e;
      requestAnimationFrame(() => { const ev = queued; queued = null; highlight(v.pick(ev.clientX, ev.clientY) ?? pinned); });
    });
    el.addEventListener('pointerleave', () => highlight(pinned));
    el.addEventListener('click', (e) => { pinned = v.pick(e.clientX, e.clientY); highlight(pinned); });
  }
  document.getElementById('fit').addEventListener('click', () => view3d.fit());
  const surfaceBox = document.getElementById('show-surfaces');
  surfaceBox.disabled = data.surfaces.length === 0;
  surfaceBox.addEventListener('change', () => { surfacesOn = surfaceBox.checked; applySurfaces(); });
  window.addEventListener('keydown', (e) => {
    if (e.key === 'f' || e.key === 'F') view3d.fit();
    if (e.key === 'Escape') { pinned = null; highlight(null); }
  });

  window.__viewer = {
    data, items, views,
    /** What each view has highlighted right now: {view3d, planeA, planeB, panel}. */
    highlighted: () => ({ view3d: view3d.highlighted, planeA: planeA.highlighted, planeB: planeB.highlighted, info: document.getElementById('info').textContent }),
    screenPoint: (view, id) => views[view].screenPoint(id),
    lineVertices: () => view3d.vertexCount(),
    benchmark: (frames) => benchmark(view3d, frames),
  };

  // Drawn: tell the tests what the page shows (after the first 3D frame).
  view3d.frameHook = () => {
    view3d.frameHook = null;
    const ds = document.body.dataset;
    ds.curves = String(data.curves.length);
    ds.points = String(data.points.length);
    ds.pairs = String(data.pairs.length);
    ds.overlaps = String(data.overlaps.length);
    ds.unresolved = String(data.unresolved.length);
    ds.ready = 'true';
  };
}

/** Orbits the camera a full turn over `frames` frames; returns frame times in ms. The readPixels
 * after each render waits for the GPU (or SwiftShader), so the time is the whole frame's work. */
function benchmark(view3d, frames = 120) {
  return new Promise((resolve) => {
    const gl = view3d.renderer.getContext();
    const pixel = new Uint8Array(4);
    const target = view3d.controls.target;
    const offset = view3d.camera.position.clone().sub(target);
    const render = [];
    const interval = [];
    let k = 0;
    let last = performance.now();
    const step = () => {
      const angle = (2 * Math.PI * k) / frames;
      const x = offset.x * Math.cos(angle) - offset.y * Math.sin(angle);
      const y = offset.x * Math.sin(angle) + offset.y * Math.cos(angle);
      view3d.camera.position.set(target.x + x, target.y + y, target.z + offset.z);
      view3d.camera.lookAt(target);
      const t0 = performance.now();
      view3d.renderer.render(view3d.scene, view3d.camera);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      const t1 = performance.now();
      render.push(t1 - t0);
      interval.push(t1 - last);
      last = t1;
      if (++k < frames) requestAnimationFrame(step);
      else {
        view3d.camera.position.copy(target).add(offset);
        view3d.controls.update();
        view3d.requestRender();
        const sorted = [...render].sort((a, b) => a - b);
        const mean = (a) => a.reduce((s, x) => s + x, 0) / a.length;
        resolve({ frames, renderMean: mean(render), renderP95: sorted[Math.floor(0.95 * (sorted.length - 1))],
                  renderMax: sorted[sorted.length - 1], intervalMean: mean(interval.slice(1)) });
      }
    };
    requestAnimationFrame(step);
  });
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
