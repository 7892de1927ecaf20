// The 3D view: see-through surfaces, every curve-like item in ONE LineSegments draw call (a
// 64-loop result or a batch scene of thousands of curves costs the same few draw calls), the
// isolated points in one Points call, and the highlighted item drawn again on top as a fat line.
// Renders on demand only (orbit, resize, highlight): an idle page costs nothing.
import {
  AmbientLight, Box3, BufferAttribute, BufferGeometry, Color, DirectionalLight, DoubleSide, Float32BufferAttribute,
  LineBasicMaterial, LineSegments, Mesh, MeshLambertMaterial, PerspectiveCamera, Points, PointsMaterial,
  Raycaster, Scene, Sphere, Vector2, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { Line2 } from 'three/examples/jsm/lines/Line2.js';
import { LineGeometry } from 'three/examples/jsm/lines/LineGeometry.js';
import { LineMaterial } from 'three/examples/jsm/lines/LineMaterial.js';
import { HIGHLIGHT, KIND_COLOURS } from './palette.js';
import { simplifyIndices } from './simplify.js';

const PICK_PIXELS = 6;   // how close (in pixels) the pointer must come to a curve to hover it
const DRAW_TOLERANCE = 2e-4;   // of the model size: what the drawn (not the stored) curves may deviate

export class View3D {
  constructor(container, data, items) {
    this.container = container;
    this.items = items;
    this.highlighted = null;   // id of the highlighted item (read by the tests through window.__viewer)
    this.renderer = new WebGLRenderer({ antialias: false });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0xffffff, 1);
    container.appendChild(this.renderer.domElement);

    this.scene = new Scene();
    this.camera = new PerspectiveCamera(35, 1, 1e-3, 1e3);
    this.camera.up.set(0, 0, 1);   // CAD models are z-up
    this.scene.add(this.camera, new AmbientLight(0xffffff, 1.2));
    const headLight = new DirectionalLight(0xffffff, 1.8);   // moves with the camera: no dark side
    headLight.position.set(0.3, 0.5, 1);
    this.camera.add(headLight);

    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());

    this.surfaces = data.surfaces.map((s) => this.addSurface(s));
    this.buildLines(DRAW_TOLERANCE * (data.size || 1));
    this.buildPoints();
    this.overlayMaterial = new LineMaterial({ color: HIGHLIGHT, linewidth: 4, depthTest: false, transparent: true });
    this.overlay = null;
    this.pointOverlay = null;
    this.raycaster = new Raycaster();

    this.pending = false;
    this.frameHook = null;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    this.fit();
  }

  addSurface(s) {
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new Float32BufferAttribute(s.xyz, 3));
    geometry.setIndex(s.index);
    geometry.computeVertexNormals();
    const [r, g, b, a] = s.color;
    // depthWrite off: the curves behind a surface stay visible through it.
    const material = new MeshLambertMaterial({
      color: new Color(r, g, b), transparent: true, opacity: a, side: DoubleSide, depthWrite: false,
      forceSinglePass: true,   // three draws transparent double-sided meshes twice otherwise: half the fill cost
    });
    const mesh = new Mesh(geometry, material);
    mesh.renderOrder = 1;
    mesh.userData.surface = s;
    this.scene.add(mesh);
    return mesh;
  }

  /** Curves, overlap outlines and unresolved outlines: vertex pairs, one colour per vertex. */
  buildLines(tolerance) {
    const itemIndex = new Map(this.items.map((it, i) => [it, i]));
    const lineItems = this.items.filter((it) => it.type !== 'point' && it.xyz.length >= 3);
    const kept = lineItems.map((it) => simplifyIndices(it.xyz, tolerance));
    const vertexCount = kept.reduce((s, k) => s + k.length, 0);
    const positions = new Float32Array(vertexCount * 3);
    const colours = new Float32Array(vertexCount * 3);
    this.vertexItem = new Int32Array(vertexCount);      // drawn vertex -> index in this.items
    this.itemSegments = new Map();                      // item id -> [first drawn vertex, count, closed]
    this.storedVertices = lineItems.reduce((s, it) => s + it.xyz.length / 3, 0);
    const colour = new Color();
    let v = 0;
    lineItems.forEach((it, j) => {
      const keep = kept[j];
      colour.set(KIND_COLOURS[it.kind]);
      keep.forEach((src, k) => {
        positions.set([it.xyz[3 * src], it.xyz[3 * src + 1], it.xyz[3 * src + 2]], (v + k) * 3);
        colours.set([colour.r, colour.g, colour.b], (v + k) * 3);
        this.vertexItem[v + k] = itemIndex.get(it);
      });
      this.itemSegments.set(it.id, [v, keep.length, it.closed]);
      v += keep.length;
    });
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(positions, 3));
    geometry.setAttribute('color', new BufferAttribute(colours, 3));
    this.lines = new LineSegments(geometry, new LineBasicMaterial({ vertexColors: true }));
    this.lines.renderOrder = 2;
    this.scene.add(this.lines);
    this.setVisible(new Set(this.items.map((it) => it.id)));
  }

  buildPoints() {
    this.pointItems = [];
    this.items.forEach((it, i) => { if (it.type === 'point') this.pointItems.push(i); });
    const pts = this.pointItems.map((i) => this.items[i]);
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new Float32BufferAttribute(pts.flatMap((it) => it.xyz), 3));
    this.points = new Points(geometry, new PointsMaterial({ color: KIND_COLOURS.point, size: 8, sizeAttenuation: false }));
    this.points.renderOrder = 3;
    this.scene.add(this.points);
  }

  /** Only the items in `visible` (a Set of ids) are drawn: the index buffer lists their segments. */
  setVisible(visible) {
    this.visible = visible;
    const index = [];
    for (const [id, [first, n, closed]] of this.itemSegments) {
      if (!visible.has(id)) continue;
      for (let k = 0; k + 1 < n; ++k) index.push(first + k, first + k + 1);
      if (closed && n > 2) index.push(first + n - 1, first);
    }
    this.lines.geometry.setIndex(index);
    this.lines.geometry.computeBoundingSphere();
    if (this.points) {
      const shown = this.pointItems.map((i, k) => (visible.has(this.items[i].id) ? k : -1)).filter((k) => k >= 0);
      this.points.geometry.setIndex(shown);   // an index on Points picks which vertices are drawn
    }
    this.requestRender();
  }

  setSurfacesVisible(on, groups = null) {
    for (const m of this.surfaces) m.visible = on && (!groups || groups.has(m.userData.surface.group + ':' + m.userData.surface.face));
    this.requestRender();
  }

  setHighlight(id) {
    if (id === this.highlighted) return;
    this.highlighted = id;
    for (const o of [this.overlay, this.pointOverlay]) if (o) { this.scene.remove(o); o.geometry.dispose(); }
    this.overlay = this.pointOverlay = null;
    const item = id && this.items.find((it) => it.id === id);
    if (item && item.type === 'point') {
      const g = new BufferGeometry();
      g.setAttribute('position', new Float32BufferAttribute(item.xyz, 3));
      this.pointOverlay = new Points(g, new PointsMaterial({ color: HIGHLIGHT, size: 14, sizeAttenuation: false, depthTest: false }));
      this.pointOverlay.renderOrder = 10;
      this.scene.add(this.pointOverlay);
    } else if (item && item.xyz.length >= 6) {
      const pos = item.closed ? [...item.xyz, item.xyz[0], item.xyz[1], item.xyz[2]] : item.xyz;
      const g = new LineGeometry();
      g.setPositions(pos);
      this.overlay = new Line2(g, this.overlayMaterial);
      this.overlay.renderOrder = 10;   // on top of the surfaces, never hidden by them
      this.scene.add(this.overlay);
    }
    this.requestRender();
  }

  /** The id of the item under the pointer (client coordinates), or null. */
  pick(clientX, clientY) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    // World size of PICK_PIXELS at the orbit target's distance: the tolerance feels the same at any zoom.
    const dist = this.camera.position.distanceTo(this.controls.target);
    const perPixel = (2 * dist * Math.tan((this.camera.fov * Math.PI) / 360)) / rect.height;
    this.raycaster.params.Line.threshold = PICK_PIXELS * perPixel;
    this.raycaster.params.Points.threshold = PICK_PIXELS * perPixel;
    let best = null;
    let bestDist = Infinity;
    for (const hit of this.raycaster.intersectObjects([this.points, this.lines], false)) {
      // The nearest to the ray wins (three sorts by depth, which prefers the wrong one of two close curves).
      const off = hit.object === this.points ? hit.distanceToRay : this.raycaster.ray.distanceToPoint(hit.pointOnLine ?? hit.point);
      const bonus = hit.object === this.points ? 0.5 * perPixel * PICK_PIXELS : 0;   // points are small targets
      if (off - bonus < bestDist) {
        bestDist = off - bonus;
        // Points report the vertex; lines the position in the index buffer (three's Line.raycast).
        best = hit.object === this.points ? this.items[this.pointItems[hit.index]]
          : this.items[this.vertexItem[this.lines.geometry.index.getX(hit.index)]];
      }
    }
    return best ? best.id : null;
  }

  /** Client coordinates of the item's middle vertex (for tests and for the list's "show"). */
  screenPoint(id) {
    const item = this.items.find((it) => it.id === id);
    if (!item || item.xyz.length < 3) return null;
    const k = Math.floor(item.xyz.length / 6) * 3;
    const p = new Vector3(item.xyz[k], item.xyz[k + 1], item.xyz[k + 2]).project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
  }

  /** Frames what is drawn (visible items and surfaces), keeping the viewing direction. */
  fit() {
    const box = new Box3();
    const p = new Vector3();
    for (const it of this.items) {
      if (!this.visible.has(it.id)) continue;
      for (let k = 0; k + 2 < it.xyz.length; k += 3) box.expandByPoint(p.set(it.xyz[k], it.xyz[k + 1], it.xyz[k + 2]));
    }
    for (const m of this.surfaces) if (m.visible) box.expandByObject(m);
    const sphere = box.isEmpty() ? new Sphere(new Vector3(), 1) : box.getBoundingSphere(new Sphere());
    const radius = Math.max(sphere.radius, 1e-6);
    const dir = this.camera.position.clone().sub(this.controls.target);
    if (dir.lengthSq() === 0) dir.set(1.0, -1.4, 0.9);
    dir.normalize();
    // The sphere fits the narrower of the two fields of view.
    const halfV = (this.camera.fov * Math.PI) / 360;
    const half = Math.min(halfV, Math.atan(Math.tan(halfV) * this.camera.aspect));
    const dist = (radius / Math.sin(half)) * 1.02;
    this.controls.target.copy(sphere.center);
    this.camera.position.copy(sphere.center).addScaledVector(dir, dist);
    this.camera.near = dist / 100;
    this.camera.far = dist * 100;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.requestRender();
  }

  resize() {
    const w = Math.max(this.container.clientWidth, 1);
    const h = Math.max(this.container.clientHeight, 1);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.overlayMaterial.resolution.set(w, h);
    this.requestRender();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.render();
    });
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    if (this.frameHook) this.frameHook();
  }

  /** Line vertices: stored in the data, and drawn after simplification (for the frame-time report). */
  vertexCount() {
    return { stored: this.storedVertices, drawn: this.vertexItem.length };
  }
}
