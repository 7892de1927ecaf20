// Browser tests of the `zonotrace view` page, in Debian's chromium driven by puppeteer-core
// (nothing is downloaded). Registered with ctest by tools/CMakeLists.txt, one ctest per check:
//   node tests/viewer/run.mjs --zonotrace BIN --out DIR CHECK
// CHECK: counts | hover | screenshot | frametime | serve | scene   (--update-reference: rewrite the PNG)
//        picture: writes docs/viewer.png (the README's picture; not a test)
// Missing chromium or node modules make a check FAIL (exit 1), never skip: scripts/setup installs both.
import { execFileSync, spawn } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const repo = resolve(here, '..', '..');
const cases = join(repo, 'tests', 'cases');
const referencePng = join(here, 'reference', 'steinmetz.png');

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exit(1);
}

const args = process.argv.slice(2);
const opt = (name, fallback) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : fallback; };
const zonotrace = opt('--zonotrace');
const out = resolve(opt('--out', join(here, 'out')));
const chromiumPath = opt('--chromium', process.env.ZT_CHROMIUM || '/usr/bin/chromium');
const update = args.includes('--update-reference');
const valued = new Set(['--zonotrace', '--out', '--chromium']);
const check = args.find((a, i) => !a.startsWith('--') && !valued.has(args[i - 1]));
if (!zonotrace || !check) fail('usage: run.mjs --zonotrace BIN [--out DIR] [--chromium PATH] counts|hover|screenshot|frametime|serve|scene');
if (!existsSync(zonotrace)) fail(`no zonotrace binary at ${zonotrace}`);
if (!existsSync(chromiumPath)) fail(`no chromium at ${chromiumPath}: apt-get install chromium (scripts/setup does)`);

let puppeteer, PNG, pixelmatch;
try {
  puppeteer = (await import('puppeteer-core')).default;
  PNG = (await import('pngjs')).PNG;
  pixelmatch = (await import('pixelmatch')).default;
} catch (e) {
  fail(`node modules missing in tests/viewer (npm ci --prefix tests/viewer; scripts/setup does): ${e.message}`);
}
mkdirSync(out, { recursive: true });

// ---- inputs: results written by the CLI under test ----------------------------------------------------
function run(...argv) {
  return execFileSync(zonotrace, argv, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}
function result(name) {
  const json = join(out, `${name}.json`);
  if (!existsSync(json)) run('intersect', join(cases, `${name}.json`), '-o', json);
  return json;
}
function page(input, name, ...extra) {
  const html = join(out, `${name}.html`);
  run('view', input, '-o', html, ...extra);
  return html;
}
function counts(jsonPath) {
  const r = JSON.parse(readFileSync(jsonPath, 'utf8'));
  return { curves: r.curves.length, points: r.isolated_points.length, pairs: 1, overlaps: r.overlaps.length,
           unresolved: r.unresolved?.length ?? 0 };
}

// ---- the browser -------------------------------------------------------------------------------------
const browser = await puppeteer.launch({
  executablePath: chromiumPath,
  headless: true,
  // SwiftShader: WebGL without a GPU, the same pixels on every machine of this image.
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox',
         '--font-render-hinting=none', '--force-color-profile=srgb', '--hide-scrollbars'],
});

/** Opens `url`; every console error, page error and request for anything but the page itself is recorded. */
async function open(url, { width = 1000, height = 600 } = {}) {
  const p = await browser.newPage();
  await p.setViewport({ width, height, deviceScaleFactor: 1 });
  const problems = [];
  p.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warn') problems.push(`console.${m.type()}: ${m.text()}`); });
  p.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  p.on('request', (r) => { if (r.url() !== url && !r.url().startsWith('data:')) problems.push(`request (not offline): ${r.url()}`); });
  await p.goto(url, { waitUntil: 'load' });
  await p.waitForFunction(() => document.body.dataset.ready === 'true', { timeout: 20000 });
  return { p, problems };
}
const fileUrl = (path) => pathToFileURL(path).href;
const shown = (p) => p.evaluate(() => ({ ...document.body.dataset }));
const frames = (p, n = 2) => p.evaluate((k) => new Promise((r) => { const f = () => (--k ? requestAnimationFrame(f) : r()); requestAnimationFrame(f); }), n);

let failures = 0;
function expect(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}
function expectCounts(ds, want, what) {
  for (const k of ['curves', 'points', 'pairs', 'overlaps', 'unresolved'].filter((key) => want[key] !== undefined))
    expect(String(want[k]) === ds[k], `${what}: ${k} shown ${ds[k]}, result has ${want[k]}`);
}

// ---- checks ------------------------------------------------------------------------------------------
const checks = {
  // The page reports what the result holds: several cases, from .json and from .glb, with and without surfaces.
  async counts() {
    const list = [
      ['steinmetz-cylinders', []], ['egg-crate-loops', []], ['dome-apex-tangent', []],   // isolated point
      ['overlap-subpatch', ['--case']], ['sphere-octant-pole-vs-plane', []], ['disjoint-gap-1e-6', []],
      ['cylinder-plane-tangent-line', ['--case']],
    ];
    for (const [name, extra] of list) {
      const json = result(name);
      const want = counts(json);
      const flags = extra.includes('--case') ? ['--case', join(cases, `${name}.json`)] : [];
      const { p, problems } = await open(fileUrl(page(json, name, ...flags)));
      expect(problems.length === 0, `${name}.json page: no console errors or requests ${problems.join('; ')}`);
      expectCounts(await shown(p), want, `${name}.json`);
      await p.close();
    }
    // An incomplete result (work budget 300): its unresolved boxes are drawn and counted.
    const incomplete = join(out, 'egg-crate-incomplete.json');
    run('intersect', join(cases, 'egg-crate-loops.json'), '--budget', '300', '-o', incomplete);
    const wantIncomplete = counts(incomplete);
    expect(wantIncomplete.unresolved > 0, `budget 300 leaves ${wantIncomplete.unresolved} unresolved box pairs`);
    {
      const { p, problems } = await open(fileUrl(page(incomplete, 'egg-crate-incomplete', '--case', join(cases, 'egg-crate-loops.json'))));
      expect(problems.length === 0, `incomplete page: no console errors ${problems.join('; ')}`);
      expectCounts(await shown(p), wantIncomplete, 'egg-crate-incomplete.json');
      await p.screenshot({ path: join(out, 'egg-crate-incomplete.png') });
      await p.close();
    }
    for (const name of ['steinmetz-cylinders', 'dome-apex-tangent']) {
      const glb = join(out, `${name}.glb`);
      run('intersect', join(cases, `${name}.json`), '--with-surfaces', '-o', glb);
      const want = counts(result(name));
      delete want.overlaps;   // a .glb has their counts only, no polygons to draw
      delete want.unresolved;
      const { p, problems } = await open(fileUrl(page(glb, `${name}-glb`)));
      expect(problems.length === 0, `${name}.glb page: no console errors ${problems.join('; ')}`);
      expectCounts(await shown(p), want, `${name}.glb`);
      const surfaces = await p.evaluate(() => window.__viewer.data.surfaces.length);
      expect(surfaces === 2, `${name}.glb: both patches drawn (${surfaces} surfaces)`);
      await p.close();
    }
  },

  // Hovering a curve in any of the three views highlights that curve in all three and describes it.
  async hover() {
    for (const name of ['steinmetz-cylinders', 'egg-crate-loops', 'dome-apex-tangent']) {
      const json = result(name);
      const r = JSON.parse(readFileSync(json, 'utf8'));
      const { p, problems } = await open(fileUrl(page(json, `${name}-hover`, '--case', join(cases, `${name}.json`))));
      const ids = r.curves.length ? [0, r.curves.length - 1].map((i) => `c${i}`) : ['p0'];
      for (const id of [...new Set(ids)]) {
        for (const view of ['view3d', 'planeA', 'planeB']) {
          const at = await p.evaluate((v, i) => window.__viewer.screenPoint(v, i), view, id);
          await p.mouse.move(at.x, at.y);
          await frames(p, 3);
          const h = await p.evaluate(() => window.__viewer.highlighted());
          expect(h.view3d === id && h.planeA === id && h.planeB === id,
            `${name}: hover ${id} in ${view} -> highlighted 3D ${h.view3d}, A ${h.planeA}, B ${h.planeB}`);
          if (id.startsWith('c')) {
            const c = r.curves[Number(id.slice(1))];
            expect(h.info.includes(`vertices  ${c.points.length}`) && h.info.includes('length') &&
                   h.info.includes(`status    ${r.status}`) && (c.closed || h.info.includes(c.ends.join(', '))),
              `${name}: info of ${id} names its ${c.points.length} vertices, length, ends and status`);
          }
          expect(await p.evaluate(() => document.body.dataset.highlight) === id, `${name}: body data-highlight = ${id}`);
          await p.mouse.move(2, 598);   // the page's bottom-left corner: nothing there
          await frames(p, 3);
          const off = await p.evaluate(() => window.__viewer.highlighted());
          expect(off.view3d === null && off.planeA === null && off.planeB === null, `${name}: moving away clears the highlight`);
        }
      }
      // A click pins the highlight; the list toggle hides the curve in all views.
      const at = await p.evaluate((i) => window.__viewer.screenPoint('planeA', i), ids[0]);
      await p.mouse.click(at.x, at.y);
      await p.mouse.move(2, 598);
      await frames(p, 3);
      expect((await p.evaluate(() => window.__viewer.highlighted())).planeB === ids[0], `${name}: click pins ${ids[0]}`);
      await p.click(`#list li[data-id="${ids[0]}"] input`);
      const hidden = await p.evaluate((i) => Object.values(window.__viewer.views).every((v) => !v.visible.has(i)), ids[0]);
      expect(hidden, `${name}: unticking ${ids[0]} in the list hides it in the three views`);
      expect(problems.length === 0, `${name}: no console errors ${problems.join('; ')}`);
      await p.close();
    }
  },

  // The picture, against the committed reference (pixelmatch, per-pixel YIQ threshold 0.1, <= 1% differ).
  async screenshot() {
    const name = 'steinmetz-cylinders';
    const { p, problems } = await open(fileUrl(page(result(name), `${name}-shot`, '--case', join(cases, `${name}.json`))));
    await frames(p, 3);
    const shot = PNG.sync.read(await p.screenshot({ type: 'png' }));
    writeFileSync(join(out, 'steinmetz.png'), PNG.sync.write(shot));
    expect(problems.length === 0, `no console errors ${problems.join('; ')}`);
    if (update) {
      mkdirSync(dirname(referencePng), { recursive: true });
      writeFileSync(referencePng, PNG.sync.write(shot, { colorType: 2 }));
      console.log(`wrote ${referencePng} (${statSync(referencePng).size} bytes)`);
    }
    if (!existsSync(referencePng)) { expect(false, `reference ${referencePng} exists`); return; }
    const ref = PNG.sync.read(readFileSync(referencePng));
    expect(ref.width === shot.width && ref.height === shot.height, `size ${shot.width}x${shot.height} = reference ${ref.width}x${ref.height}`);
    if (ref.width !== shot.width || ref.height !== shot.height) return;
    const diff = new PNG({ width: ref.width, height: ref.height });
    const bad = pixelmatch(ref.data, shot.data, diff.data, ref.width, ref.height, { threshold: 0.1 });
    writeFileSync(join(out, 'steinmetz-diff.png'), PNG.sync.write(diff));
    const share = bad / (ref.width * ref.height);
    expect(share <= 0.01, `screenshot: ${bad} pixels (${(100 * share).toFixed(3)}%) differ from the reference (limit 1%; ${out}/steinmetz-diff.png)`);
  },

  // Frame time while orbiting, on the egg-crate case (and on it tiled 8x: 64 loops).
  async frametime() {
    const json = result('egg-crate-loops');
    const r = JSON.parse(readFileSync(json, 'utf8'));
    // 64 loops: the 8 loops of the case in an 8x1 row of translated copies (a bigger page, the same kind).
    const tiled = { ...r, curves: [] };
    for (let k = 0; k < 8; ++k)
      for (const c of r.curves) tiled.curves.push({ ...c, points: c.points.map(([x, y, z]) => [x + 2.2 * k, y, z]) });
    const tiledPath = join(out, 'egg-crate-64.json');
    writeFileSync(tiledPath, JSON.stringify(tiled));
    for (const [path, name, extra] of [[json, 'egg-crate-loops', ['--case', join(cases, 'egg-crate-loops.json')]],
                                       [tiledPath, 'egg-crate-64', []]]) {
      const html = page(path, `${name}-frametime`, ...extra);
      const { p, problems } = await open(fileUrl(html), { width: 1280, height: 800 });
      const b = await p.evaluate(() => window.__viewer.benchmark(120));
      const n = await p.evaluate(() => ({ curves: window.__viewer.data.curves.length, vertices: window.__viewer.lineVertices() }));
      console.log(`frametime ${name}: ${n.curves} curves, ${n.vertices.stored} vertices (${n.vertices.drawn} drawn), page ${statSync(html).size} bytes: ` +
        `render ${b.renderMean.toFixed(2)} ms/frame mean, p95 ${b.renderP95.toFixed(2)}, max ${b.renderMax.toFixed(2)}; ` +
        `frame interval ${b.intervalMean.toFixed(2)} ms`);
      expect(problems.length === 0, `${name}: no console errors ${problems.join('; ')}`);
      // Software rendering (SwiftShader) on a shared, loaded 2-core machine: a loose regression bound
      // (an empty frame alone costs 15-20 ms there at 1280x800); the numbers above are the measurement.
      expect(b.renderP95 < 150, `${name}: p95 render time ${b.renderP95.toFixed(2)} ms < 150 ms`);
      await p.close();
    }
  },

  // --serve: the same page over http://127.0.0.1 (loopback only).
  async serve() {
    const json = result('steinmetz-cylinders');
    const child = spawn(zonotrace, ['view', json, '--serve', '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    try {
      const url = await new Promise((ok, bad) => {
        let text = '';
        child.stdout.on('data', (d) => { text += d; const m = /serving (http:\/\/127\.0\.0\.1:\d+\/)/.exec(text); if (m) ok(m[1]); });
        child.on('exit', (code) => bad(new Error(`zonotrace view --serve exited ${code}`)));
        setTimeout(() => bad(new Error('no "serving" line within 10 s')), 10000);
      });
      expect(/^http:\/\/127\.0\.0\.1:/.test(url), `serves on the loopback address only: ${url}`);
      const { p, problems } = await open(url);
      expectCounts(await shown(p), counts(json), 'served page');
      expect(problems.length === 0, `served page: no console errors ${problems.join('; ')}`);
      const missing = await fetch(url + 'other');
      expect(missing.status === 404, `anything but / is 404 (got ${missing.status})`);
      await p.close();
    } finally {
      child.kill('SIGTERM');
    }
  },

  // A batch scene (.glb): face pairs listed, one pair isolated, counts as the job's records say.
  // screw.step against a moved copy (the README's picture): 12 face pairs with curves, a few seconds.
  async scene() {
    const glb = join(out, 'screw.glb');
    const transform = '0.9444958633781813,-0.3185433245058237,0.08035990588771037,2.1,0.32494764796218734,0.9418273952713629,' +
      '-0.08584977344292881,1.3,-0.04833828860589183,0.1071975182974745,0.9930619829222727,3.7';
    try {
      execFileSync(zonotrace, ['batch', join(repo, 'tests', 'data', 'step', 'screw.step'), '--transform-b', transform,
                               '--progress', 'none', '-o', glb], { stdio: 'ignore' });
    } catch (e) { if (!existsSync(glb)) throw e; }   // exit 2 (some pair incomplete) still writes the scene
    const records = readFileSync(`${glb}.jsonl`, 'utf8').trim().split('\n').map((l) => JSON.parse(l)).filter((x) => x.face_a !== undefined);
    const drawnCurves = (x) => (x.curves ?? []).filter((c) => c.points.length).length;
    const drawn = records.filter((x) => drawnCurves(x) + (x.isolated_points?.length ?? 0) > 0);
    const want = {
      curves: drawn.reduce((s, x) => s + drawnCurves(x), 0),
      points: drawn.reduce((s, x) => s + (x.isolated_points?.length ?? 0), 0),
      pairs: drawn.length,
    };
    const html = page(glb, 'screw');
    const { p, problems } = await open(fileUrl(html), { width: 1280, height: 800 });
    expectCounts(await shown(p), want, 'screw.glb scene');
    expect(problems.length === 0, `scene: no console errors ${problems.join('; ')}`);
    const b = await p.evaluate(() => window.__viewer.benchmark(60));
    const n = await p.evaluate(() => ({ curves: window.__viewer.data.curves.length, vertices: window.__viewer.lineVertices(), surfaces: window.__viewer.data.surfaces.length }));
    console.log(`frametime screw scene: ${n.curves} curves, ${n.vertices.stored} vertices (${n.vertices.drawn} drawn), ${n.surfaces} faces, page ${statSync(html).size} bytes: ` +
      `render ${b.renderMean.toFixed(2)} ms/frame mean, p95 ${b.renderP95.toFixed(2)}`);
    if (want.pairs > 0) {
      await p.select('#pair', '0');
      const visible = await p.evaluate(() => [...window.__viewer.views.view3d.visible]);
      const ids = await p.evaluate(() => window.__viewer.items.filter((it) => it.pair === 0).map((it) => it.id));
      expect(visible.length === ids.length && ids.every((i) => visible.includes(i)), `isolating pair 0 shows its ${ids.length} items only`);
    }
    await p.close();
  },
};

// The README's picture: egg-crate-loops with both patches, one loop hovered.
checks.picture = async () => {
  const name = 'egg-crate-loops';
  const { p } = await open(fileUrl(page(result(name), `${name}-picture`, '--case', join(cases, `${name}.json`))), { width: 1200, height: 640 });
  const at = await p.evaluate(() => window.__viewer.screenPoint('view3d', 'c5'));
  await p.mouse.move(at.x, at.y);
  await frames(p, 3);
  const png = join(repo, 'docs', 'viewer.png');
  writeFileSync(png, PNG.sync.write(PNG.sync.read(await p.screenshot({ type: 'png' })), { colorType: 2 }));
  console.log(`wrote ${png} (${statSync(png).size} bytes)`);
};

if (!checks[check]) fail(`unknown check '${check}'`);
try {
  await checks[check]();
} catch (e) {
  console.error(e);
  failures += 1;
} finally {
  await browser.close();
}
console.log(failures ? `${check}: ${failures} failure(s)` : `${check}: all passed`);
process.exit(failures ? 1 : 0);
