// Headless Chromium test of the demo page, for WebGL2 and for WebGPU (SwiftShader).
//
// For each backend: load the page, check the backend the page reports, check that the canvas
// shows the robot (pixels differ from the background where the arm is, by forward kinematics
// and a pinhole projection computed here, independently of the page: geometry.mjs), drag a grasp point with the mouse, and check through `window.graspik` that
// the target moved, the solver re-converged (status found) and the fingertip reached the moved
// target. Then measure the frame rate while a solve is replayed and the time of a solve from
// scratch. Screenshots go to target/browser-test/.
//
//   node tests/browser/demo.test.mjs [--backend webgl|webgpu|both] [--port N] [--url URL]
// Without --url it serves the repository root itself (python3 -m http.server).

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdirSync, writeFileSync, existsSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { decodePng } from './png.mjs';
import { armPoints, project } from './geometry.mjs';
import { readUrdf, linkPoses, meshCentroids, origin, mul } from './urdf.mjs';
import { readFileSync } from 'node:fs';

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, '../..');
const args = process.argv.slice(2);
const opt = (name, dflt) => { const i = args.indexOf(`--${name}`); return i >= 0 ? args[i + 1] : dflt; };
const which = opt('backend', 'both');
const scale = opt('scale', '');
const port = Number(opt('port', String(8700 + Math.floor(Math.random() * 200))));
const outDir = join(root, 'target', 'browser-test');
mkdirSync(outDir, { recursive: true });

const BASE = ['--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--disable-gpu-sandbox'];
const FLAGS = {
  webgl: [...BASE, '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  webgpu: [...BASE, '--enable-unsafe-webgpu', '--use-angle=swiftshader', '--enable-features=Vulkan', '--use-vulkan=swiftshader'],
};
const EXPECT = { webgl: 'WebGL2', webgpu: 'WebGPU' };
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';

let failures = 0;
const results = {};
function check(cond, what) {
  if (cond) console.log(`  ok   ${what}`);
  else { console.log(`  FAIL ${what}`); failures++; }
  return cond;
}

async function waitFor(page, fn, arg, timeout, what) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 50 });
    return true;
  } catch {
    const s = await page.evaluate(() => (window.graspik && window.graspik.state ? window.graspik.state() : window.graspik));
    console.log(`  (timed out after ${timeout} ms waiting for ${what}; state: ${JSON.stringify(s && { status: s.status, iterations: s.iterations, atEnd: s.atEnd, error: s.error }).slice(0, 300)})`);
    return false;
  }
}

function serve() {
  return new Promise((res, rej) => {
    const p = spawn('python3', ['-m', 'http.server', String(port), '--bind', '127.0.0.1'], { cwd: root, stdio: ['ignore', 'ignore', 'pipe'] });
    p.on('error', rej);
    const t0 = Date.now();
    const poll = async () => {
      try { const r = await fetch(`http://127.0.0.1:${port}/index.html`); if (r.ok) return res(p); } catch { /* not yet */ }
      if (Date.now() - t0 > 10000) return rej(new Error('http.server did not start'));
      setTimeout(poll, 100);
    };
    poll();
  });
}

/** Pixels of the screenshot within `r` px of (x, y) (CSS px = screenshot px at scale 1). */
function differsNear(img, x, y, r, bg, tol) {
  for (let dy = -r; dy <= r; dy++) for (let dx = -r; dx <= r; dx++) {
    const px = Math.round(x + dx), py = Math.round(y + dy);
    if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
    const i = (py * img.width + px) * 4;
    const d = Math.abs(img.data[i] - bg[0]) + Math.abs(img.data[i + 1] - bg[1]) + Math.abs(img.data[i + 2] - bg[2]);
    if (d > tol) return true;
  }
  return false;
}

/** Layout faults on the page now: an element whose box leaves its card's sideways, a plot
 * label (as the plot recorded it) outside its canvas. */
async function layoutProblems(page) {
  return page.evaluate(() => {
    const out = [];
    const name = (el) => `${el.tagName.toLowerCase()}${el.id ? `#${el.id}` : ''}${typeof el.className === 'string' && el.className ? `.${el.className.split(' ')[0]}` : ''}`;
    for (const card of document.querySelectorAll('.card')) {
      const c = card.getBoundingClientRect();
      if (c.width === 0 || card.closest('[hidden]')) continue;
      const title = (card.querySelector('h2, summary') || card).textContent.trim().slice(0, 20);
      for (const el of card.querySelectorAll('*')) {
        const r = el.getBoundingClientRect();
        if ((r.width === 0 && r.height === 0) || el.closest('[hidden]') || el.closest('option')) continue;
        if (r.left < c.left - 1 || r.right > c.right + 1) out.push(`${name(el)} in "${title}": ${r.left.toFixed(0)}–${r.right.toFixed(0)} past ${c.left.toFixed(0)}–${c.right.toFixed(0)}`);
      }
    }
    for (const cv of document.querySelectorAll('canvas.plot')) {
      if (cv.closest('[hidden]') || cv.clientWidth === 0) continue;
      for (const { text, box } of JSON.parse(cv.dataset.labels || '[]')) {
        if (box[0] < -0.5 || box[1] < -0.5 || box[2] > cv.clientWidth + 0.5 || box[3] > cv.clientHeight + 0.5) {
          out.push(`label "${text}" of #${cv.id} at [${box.map((v) => v.toFixed(0))}] outside ${cv.clientWidth}×${cv.clientHeight}`);
        }
      }
    }
    return out;
  });
}

async function runBackend(browserName, url) {
  console.log(`\n== ${browserName} ==`);
  const browser = await chromium.launch({ executablePath: chromiumPath, headless: true, args: FLAGS[browserName] });
  const page = await browser.newPage({ viewport: { width: 1400, height: 860 }, deviceScaleFactor: 1 });
  const logs = [];
  page.on('console', (m) => { logs.push(`${m.type()}: ${m.text()}`); });
  page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
  const r = { backend: browserName };
  try {
    const t0 = Date.now();
    await page.goto(`${url}?backend=${browserName}${scale ? `&scale=${scale}` : ''}`, { waitUntil: 'load' });
    const started = await waitFor(page, () => window.graspik && (window.graspik.ready || window.graspik.error), null, 60000, 'the demo to start');
    const err = await page.evaluate(() => window.graspik && window.graspik.error);
    if (!check(started && !err, `page started (${err || 'no error'})`)) throw new Error(err || 'did not start');
    r.startMs = Date.now() - t0;
    const backend = await page.evaluate(() => window.graspik.backend);
    check(backend === EXPECT[browserName], `backend shown is ${backend} (want ${EXPECT[browserName]})`);
    const shown = await page.textContent('#backend');
    check(shown === EXPECT[browserName], `page badge says "${shown}"`);

    let s = await page.evaluate(() => window.graspik.state());
    r.adapter = s.adapter; r.samples = s.samples; r.format = s.format;
    r.drawingScale = await page.evaluate(() => window.graspik.scale);
    r.canvasPixels = await page.evaluate(() => [document.getElementById('canvas').width, document.getElementById('canvas').height]);
    check(s.status === 'found' && s.solution.found, `opening grasp already solved (status ${s.status}, ${s.solution && s.solution.iterations} iterations, ${s.computeMs.toFixed(1)} ms)`);
    r.openingSolve = { iterations: s.solution.iterations, retrials: s.solution.retrials, ms: s.computeMs };
    await page.waitForTimeout(600);

    // ---- the canvas shows the robot ----
    const box = await page.locator('#canvas').boundingBox();
    const shot = await page.screenshot();
    writeFileSync(join(outDir, `${browserName}-opening.png`), shot);
    const img = decodePng(shot);
    const at = (x, y) => { const i = (Math.round(y) * img.width + Math.round(x)) * 4; return [img.data[i], img.data[i + 1], img.data[i + 2]]; };
    const bg = at(box.x + 6, box.y + 6);
    check(bg[0] < 60 && bg[1] < 60 && bg[2] < 70, `canvas corner is the dark background ${JSON.stringify(bg)}`);
    s = await page.evaluate(() => window.graspik.state());
    const spec = JSON.parse(await page.evaluate(() => window.graspik.demo.modelJson()));
    const robotAt = (st, sp, image) => {
      const pts = armPoints(sp, st.jointsDeg).map((p) => project(st.camera, st.viewport, p))
        .filter((p) => p && p[0] >= 0 && p[1] >= 0 && p[0] < st.viewport[0] && p[1] < st.viewport[1]);
      const hit = pts.filter(([x, y]) => differsNear(image, box.x + x, box.y + y, 2, bg, 40)).length;
      // The page's own projection of its frames agrees with the independent one.
      const pageFrames = st.armScreen.slice(0, sp.arm.length);
      const ours = armPoints(sp, st.jointsDeg, Infinity).map((p) => project(st.camera, st.viewport, p));
      const off = Math.max(...pageFrames.map((q, i) => (ours[i] ? Math.hypot(q[0] - ours[i][0], q[1] - ours[i][1]) : Infinity)));
      return { pts: pts.length, hit, off };
    };
    const arm = robotAt(s, spec, img);
    check(arm.pts >= 4 && arm.hit === arm.pts, `robot pixels at all ${arm.pts} arm points placed by independent FK and projection (${arm.hit} differ from the background)`);
    check(arm.off < 1.5, `the page projects the arm's frames where the independent projection does (within ${arm.off.toFixed(2)} px)`);
    let fg = 0, total = 0;
    for (let y = box.y; y < box.y + box.height; y += 4) for (let x = box.x; x < box.x + box.width; x += 4) {
      total++;
      const c = at(x, y);
      if (Math.abs(c[0] - bg[0]) + Math.abs(c[1] - bg[1]) + Math.abs(c[2] - bg[2]) > 60) fg++;
    }
    check(fg / total > 0.01 && fg / total < 0.9, `drawn (non-background) pixels cover ${(100 * fg / total).toFixed(1)}% of the canvas`);

    // ---- camera: mouse orbit, wheel zoom, right-drag pan, two-finger pinch ----
    const cam0 = s.camera;
    await page.mouse.move(box.x + 60, box.y + box.height - 80);
    await page.mouse.down();
    await page.mouse.move(box.x + 160, box.y + box.height - 60, { steps: 5 });
    await page.mouse.up();
    let cam = (await page.evaluate(() => window.graspik.state())).camera;
    check(Math.abs(cam.yawDeg - cam0.yawDeg) > 10, `mouse drag on empty space orbits (yaw ${cam0.yawDeg.toFixed(1)}° → ${cam.yawDeg.toFixed(1)}°)`);
    await page.mouse.move(box.x + box.width / 2, box.y + 40);
    await page.mouse.wheel(0, -400);
    await page.waitForTimeout(100);
    const cam1 = (await page.evaluate(() => window.graspik.state())).camera;
    check(cam1.distance < cam.distance * 0.9, `wheel zooms in (distance ${cam.distance.toFixed(0)} → ${cam1.distance.toFixed(0)} mm)`);
    await page.mouse.move(box.x + 80, box.y + 80);
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(box.x + 140, box.y + 110, { steps: 4 });
    await page.mouse.up({ button: 'right' });
    const cam2 = (await page.evaluate(() => window.graspik.state())).camera;
    const panned = Math.hypot(...cam2.target.map((v, i) => v - cam1.target[i]));
    check(panned > 20, `right-drag pans (target moved ${panned.toFixed(0)} mm)`);
    await page.evaluate(({ bx, by }) => {
      const c = document.getElementById('canvas');
      const ev = (type, id, x, y) => c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', clientX: bx + x, clientY: by + y, bubbles: true, isPrimary: id === 11 }));
      ev('pointerdown', 11, 300, 300); ev('pointerdown', 12, 340, 300);
      for (let i = 1; i <= 5; i++) { ev('pointermove', 11, 300 - 20 * i, 300); ev('pointermove', 12, 340 + 20 * i, 300); }
      ev('pointerup', 11, 200, 300); ev('pointerup', 12, 440, 300);
    }, { bx: box.x, by: box.y });
    const cam3 = (await page.evaluate(() => window.graspik.state())).camera;
    check(cam3.distance < cam2.distance * 0.6, `two-finger pinch zooms (distance ${cam2.distance.toFixed(0)} → ${cam3.distance.toFixed(0)} mm)`);
    await page.click('#view-robot');
    await page.waitForTimeout(400);
    s = await page.evaluate(() => window.graspik.state());

    // ---- drag grasp point 2 (finger 2) across the top face ----
    const k = 1;
    const before = s.targets[k];
    const from = await page.evaluate((kk) => window.graspik.pointScreen(kk, 0, 0), k);
    const to = await page.evaluate((kk) => window.graspik.pointScreen(kk, 24, 14), k);
    await page.mouse.move(box.x + from[0], box.y + from[1]);
    await page.mouse.down();
    const steps = 12;
    const tDrag = Date.now();
    for (let i = 1; i <= steps; i++) {
      await page.mouse.move(box.x + from[0] + ((to[0] - from[0]) * i) / steps, box.y + from[1] + ((to[1] - from[1]) * i) / steps);
      await page.waitForTimeout(30);
    }
    const mid = await page.evaluate(() => window.graspik.state());
    check(mid.dragging, 'the page registered a drag of the grasp point');
    await page.mouse.up();
    const conv = await waitFor(page, () => { const s = window.graspik.state(); return !s.dragging && s.status !== 'running' && s.atEnd; }, null, 60000, 're-solve and replay to finish');
    s = await page.evaluate(() => window.graspik.state());
    r.dragToConvergedMs = Date.now() - tDrag;
    const moved = Math.hypot(...s.targets[k].pos.map((v, i) => v - before.pos[i]));
    check(moved > 10, `target ${k + 1} moved ${moved.toFixed(1)} mm on face ${s.targets[k].face} (uv ${s.targets[k].uv.map((v) => v.toFixed(1))})`);
    const drag = await page.evaluate(() => window.graspik.history());
    check(drag.iters.length > 1 || s.solution.iterations === 0, `the release replays the drag's last solve (${drag.iters.length} recorded frames)`);
    check(conv && s.status === 'found' && s.solution.found, `re-converged after the drag: status ${s.status}, ${s.kind} start, ${s.solution && s.solution.iterations} iterations, ${s.solution && s.solution.retrials} retries`);
    check(s.solution && s.solution.fingers[k].positionMm < 1.0 && s.solution.fingers[k].angleDeg < 1.0,
      `fingertip ${k + 1} reached the moved target: ${s.solution && s.solution.fingers[k].positionMm.toFixed(3)} mm, ${s.solution && s.solution.fingers[k].angleDeg.toFixed(3)}°`);
    const tip = s.tips[k].pos;
    const gap = Math.hypot(...tip.map((v, i) => v - s.targets[k].pos[i]));
    check(gap < 1.0, `the fingertip drawn is at the moved target (${gap.toFixed(3)} mm)`);
    r.warmSolve = { iterations: s.solution.iterations, retrials: s.solution.retrials, computeMs: s.computeMs };
    writeFileSync(join(outDir, `${browserName}-after-drag.png`), await page.screenshot());

    // ---- collisions: the table and the obstacle drawn, red links, the toggles, the obstacle drag ----
    // Red pixels of the canvas (the collision colour #ff2d2d, lit): none of the page's other
    // colours has both green and blue this low with red this high.
    const redPixels = (image) => {
      let n = 0;
      for (let y = Math.round(box.y); y < Math.round(box.y + box.height); y++) {
        for (let x = Math.round(box.x); x < Math.round(box.x + box.width); x++) {
          const i = (y * image.width + x) * 4;
          if (image.data[i] > 150 && image.data[i + 1] < 60 && image.data[i + 2] < 60) n++;
        }
      }
      return n;
    };
    const settle = (what) => waitFor(page, () => { const s = window.graspik.state(); return s.status !== 'running' && s.atEnd; }, null, 60000, what);
    await page.click('#reset');
    await settle('the opening scene again');
    s = await page.evaluate(() => window.graspik.state());
    check(s.collision.enabled && s.status === 'found' && s.solution.clearanceMm >= 0 && s.collision.colliding.length === 0,
      `the opening grasp is collision-free: clearance ${s.solution.clearanceMm && s.solution.clearanceMm.toFixed(1)} mm (closest ${s.solution.closest && s.solution.closest.join(' – ')})`);
    const t = s.collision.table;
    // The preset box stands on its long side: its local y axis is vertical.
    const boxBottom = s.object.center[2] - s.half[1];
    check(Math.abs(t.center[2] + t.half[2] - boxBottom) < 0.5, `the box stands on the table (table top ${(t.center[2] + t.half[2]).toFixed(1)} mm, box bottom ${boxBottom.toFixed(1)} mm)`);
    const imgOn0 = decodePng(await page.screenshot());
    const os = s.collision.obstacleScreen;
    check(os && differsNear(imgOn0, box.x + os[0], box.y + os[1] + 6, 3, bg, 40), 'the obstacle is drawn where the page projects its top');
    const caption0 = await page.textContent('#collision-status');
    check(/is clear: closest pair/.test(caption0), `the collisions card: "${caption0.slice(0, 90)}"`);
    const red0 = redPixels(imgOn0);
    // Collisions off, finger 1's point round the corner onto the box's end face (−x).
    await page.click('#collisions');
    await settle('the solve with collisions off');
    await page.evaluate(() => window.graspik.demo.setPoint(0, 1, 0, 0));
    await settle('finger 1 on the end face, collisions off');
    await page.waitForTimeout(300);
    s = await page.evaluate(() => window.graspik.state());
    const shotOff = await page.screenshot();
    writeFileSync(join(outDir, `${browserName}-collisions-off.png`), shotOff);
    const redOff = redPixels(decodePng(shotOff));
    const captionOff = await page.textContent('#collision-status');
    check(!s.collision.enabled && s.solution.found && s.solution.clearanceMm === null && s.collision.colliding.length > 0,
      `collisions off: found kinematically, and ${s.collision.colliding.length} links collide (${s.collision.colliding.slice(0, 3).join(', ')}…), clearance ${s.collision.clearanceMm.toFixed(1)} mm`);
    check(redOff > red0 + 150, `collisions off: the colliding links are drawn red (${redOff} red pixels, ${red0} before)`);
    check(/collides: .* mm into .*Collisions are off/.test(captionOff), `the card says so: "${captionOff.slice(0, 100)}…"`);
    // Collisions on: the same move from the opening answer is solved clear.
    await page.click('#collisions');
    await page.click('#reset');
    await settle('the opening scene, collisions on');
    await page.evaluate(() => window.graspik.demo.setPoint(0, 1, 0, 0));
    await settle('finger 1 on the end face, collisions on');
    await page.waitForTimeout(300);
    s = await page.evaluate(() => window.graspik.state());
    const shotOn = await page.screenshot();
    writeFileSync(join(outDir, `${browserName}-collisions-on.png`), shotOn);
    const redOn = redPixels(decodePng(shotOn));
    check(s.collision.enabled && s.status === 'found' && s.solution.clearanceMm >= -1 && s.collision.colliding.length === 0,
      `collisions on: found and clear (clearance ${s.solution.clearanceMm && s.solution.clearanceMm.toFixed(1)} mm, ${s.solution.iterations} iterations)`);
    check(redOn < red0 + 50, `collisions on: no red link (${redOn} red pixels)`);
    // The geometry toggle draws the collision solids instead of the links.
    await page.click('#show-geometry');
    await page.waitForTimeout(300);
    const shotGeoPng = await page.screenshot();
    writeFileSync(join(outDir, `${browserName}-collision-geometry.png`), shotGeoPng);
    const shotGeo = decodePng(shotGeoPng);
    const imgOn = decodePng(shotOn);
    let changedGeo = 0;
    for (let i = 0; i < shotGeo.data.length; i += 4 * 37) if (Math.abs(shotGeo.data[i] - imgOn.data[i]) > 30) changedGeo++;
    check((await page.evaluate(() => window.graspik.state().collision.showGeometry)) && changedGeo > 50, `the geometry toggle changes the picture (${changedGeo} sampled pixels)`);
    await page.click('#show-geometry');
    // Dragging the obstacle moves it on the table (same height) and re-solves.
    s = await page.evaluate(() => window.graspik.state());
    const ob0 = s.collision.obstacle.center;
    const op = s.collision.obstacleScreen;
    await page.mouse.move(box.x + op[0], box.y + op[1] + 8);
    await page.mouse.down();
    for (let i = 1; i <= 8; i++) { await page.mouse.move(box.x + op[0] + 6 * i, box.y + op[1] + 8 + 3 * i); await page.waitForTimeout(30); }
    await page.mouse.up();
    await settle('the solve after the obstacle drag');
    s = await page.evaluate(() => window.graspik.state());
    const ob1 = s.collision.obstacle.center;
    check(Math.hypot(ob1[0] - ob0[0], ob1[1] - ob0[1]) > 10 && Math.abs(ob1[2] - ob0[2]) < 1e-3,
      `the obstacle dragged ${Math.hypot(ob1[0] - ob0[0], ob1[1] - ob0[1]).toFixed(0)} mm along the table`);
    await page.click('#reset');
    await settle('the opening scene after the collision checks');

    // ---- the options form: a bad value is an error naming the option, nothing else changes ----
    const optsBefore = (await page.evaluate(() => window.graspik.state())).options;
    // 2·10⁸ passes the form's own checks (min 1, step 1) and is over graspik's limit of 10⁸.
    await page.fill('#params input[name=maxIterations]', '200000000');
    await page.click('#params button[type=submit]');
    await page.waitForTimeout(150);
    const optErr = await page.textContent('#error');
    const optsAfter = (await page.evaluate(() => window.graspik.state())).options;
    check(/maxIterations/.test(optErr) && optsAfter.maxIterations === optsBefore.maxIterations,
      `I_max = 2e8 is refused by name ("${optErr.slice(0, 60)}…"), I_max stays ${optsAfter.maxIterations}`);
    await page.fill('#params input[name=maxIterations]', String(optsBefore.maxIterations));

    // ---- frame rate while a solve from scratch is replayed; solve time ----
    await page.click('#solve-scratch');
    await page.waitForTimeout(300);
    const fps = [];
    for (let i = 0; i < 4; i++) { await page.waitForTimeout(1000); fps.push(await page.evaluate(() => [window.graspik.drawFps, window.graspik.rafFps])); }
    s = await page.evaluate(() => window.graspik.state());
    r.fpsWhileReplaying = fps.map((f) => f[0].toFixed(1));
    r.rafFps = fps.map((f) => f[1].toFixed(1));
    r.renderMs = s.renderMs;
    r.jsFrameMs = await page.evaluate(() => window.graspik.frameMs);
    r.panelMs = await page.evaluate(() => window.graspik.panelMs);
    check(s.status === 'found', `solve from scratch found (${s.solution && s.solution.iterations} iterations, ${s.computeMs.toFixed(1)} ms solver time, ${s.wallMs.toFixed(0)} ms wall with the per-frame budget)`);

    // ⏭ on a finished run leaves it at its end (it used to replay from the first frame).
    await waitFor(page, () => window.graspik.state().status !== 'running', null, 60000, 'the solve to finish');
    await page.click('#to-end');
    await page.waitForTimeout(400);
    s = await page.evaluate(() => window.graspik.state());
    check(s.atEnd && s.frame + 1 === s.frames, `⏭ leaves a finished run at its end (frame ${s.frame + 1} of ${s.frames})`);
    // Each method's own iteration limit is the one the page quotes: the paper's I_max option,
    // DLS's 7,000 and the fast solver's 10,000 (their defaults, README "Beyond the paper").
    const limits = await page.evaluate(async () => {
      const d = window.graspik.demo; const out = {};
      for (const m of ['dls', 'fast', 'paper']) { d.setMethod(m, false); d.solveFromScratch(); out[m] = d.state().runMaxIterations; }
      return out;
    });
    check(limits.paper === s.options.maxIterations && limits.dls === 7000 && limits.fast === 10000,
      `the status quotes each method's own I_max (${JSON.stringify(limits)})`);
    await waitFor(page, () => window.graspik.state().status !== 'running', null, 60000, 'the paper solve');
    r.scratchSolve = { iterations: s.solution && s.solution.iterations, retrials: s.solution && s.solution.retrials, computeMs: s.computeMs, wallMs: s.wallMs };
    writeFileSync(join(outDir, `${browserName}-replay.png`), await page.screenshot());
    // The teaching caption's claim, at every third recorded move of this run (exact mode): it
    // says the clamp missed only when the two angles it shows differ modulo 360° (73 moves of
    // the opening run said so of angles 360° apart).
    const claims = await page.evaluate(() => {
      const d = window.graspik.demo, n = window.graspik.state().frames, out = { checked: 0, claims: 0, false: [] };
      for (let i = 1; i < n; i += 3) {
        d.seek(i); window.graspik.refresh();
        const t = document.getElementById('curve-caption').textContent;
        const m = t.match(/exact minimum in range at (-?[\d.]+)°? · ● chosen (-?[\d.]+)°?/);
        if (!m) continue;
        out.checked++;
        if (/missed/.test(t)) {
          out.claims++;
          const gap = Math.abs((((Number(m[1]) - Number(m[2])) % 360) + 540) % 360 - 180);
          if (gap <= 0.5) out.false.push(`frame ${i}: ${m[1]} vs ${m[2]}`);
        }
      }
      d.seek(1e12); window.graspik.refresh();
      return out;
    });
    check(claims.checked > 100 && claims.false.length === 0, `the curve caption claims a missed minimum only for angles that differ modulo 360°: ${claims.claims} claims in ${claims.checked} moves checked${claims.false.length ? `, false: ${claims.false.slice(0, 3).join('; ')}` : ''}`);
    // A long run replays within maxReplayS: faster than the slider when it must, and the
    // speed label says the speed actually used.
    const sR = await page.evaluate(() => window.graspik.state());
    const labelR = await page.textContent('#speed-label');
    const shownSpeed = sR.replaySpeed === null ? 'live' : `${Math.round(sR.replaySpeed).toLocaleString('en-US')} it/s`;
    check((sR.speed === null || sR.replaySpeed * sR.maxReplayS >= sR.iterations - 1e-6) && labelR === shownSpeed,
      `a ${sR.iterations}-iteration run replays in at most ${sR.maxReplayS} s at ${labelR} (slider ${sR.speed === null ? 'live' : `${sR.speed} it/s`})`);

    // ---- an unreachable grasp says so and the page stays responsive ----
    await page.click('#unreachable');
    const tU = Date.now();
    let maxGap = 0, last = Date.now();
    const done = await (async () => {
      while (Date.now() - tU < 60000) {
        const t = Date.now();
        const st = await page.evaluate(() => window.graspik.state().status);
        maxGap = Math.max(maxGap, Date.now() - t);
        if (st === 'notFound') return true;
        await page.waitForTimeout(100);
        last = t;
      }
      return false;
    })();
    void last;
    s = await page.evaluate(() => window.graspik.state());
    check(done && s.status === 'notFound' && !s.solution.found && s.solution.ended === 'unreachable' && s.iterations === 0,
      `unreachable grasp answered by the reach bounds after ${s.iterations} iterations, ${((Date.now() - tU) / 1000).toFixed(2)} s: ${s.solution && s.solution.reason}`);
    check(/mm/.test((s.solution && s.solution.reason) || ''), 'the reason names the distance and the bound in mm');
    // The box sent out of reach is still in the picture: the camera followed it.
    // Its corners from the state's centre, half sizes and Z–Y–X angles, rotated here.
    const rad = (d) => d * Math.PI / 180;
    const [cy, sy_, cp, sp, cr, sr] = [Math.cos(rad(s.object.yaw)), Math.sin(rad(s.object.yaw)), Math.cos(rad(s.object.pitch)), Math.sin(rad(s.object.pitch)), Math.cos(rad(s.object.roll)), Math.sin(rad(s.object.roll))];
    const R = [[cy * cp, cy * sp * sr - sy_ * cr, cy * sp * cr + sy_ * sr], [sy_ * cp, sy_ * sp * sr + cy * cr, sy_ * sp * cr - cy * sr], [-sp, cp * sr, cp * cr]];
    const corners = [];
    for (const sx of [-1, 1]) for (const sy of [-1, 1]) for (const sz of [-1, 1]) {
      const local = [sx * s.half[0], sy * s.half[1], sz * s.half[2]];
      corners.push([0, 1, 2].map((i) => s.object.center[i] + R[i][0] * local[0] + R[i][1] * local[1] + R[i][2] * local[2]));
    }
    const cornerPx = corners.map((c) => project(s.camera, s.viewport, c));
    check(cornerPx.every((p) => p && p[0] >= 0 && p[1] >= 0 && p[0] <= s.viewport[0] && p[1] <= s.viewport[1]), 'the camera follows the box out of reach: all its corners are in the view');
    check(maxGap < 1000, `page answered every poll during the long solve (slowest ${maxGap} ms)`);
    await waitFor(page, () => /Unreachable/.test(document.getElementById('status').textContent), null, 10000, 'the status line');
    const statusText = await page.textContent('#status');
    check(/Unreachable: fingertip/.test(statusText), `status line: "${statusText.slice(0, 90)}…"`);
    r.unreachable = { iterations: s.iterations, computeMs: s.computeMs, wallMs: s.wallMs, slowestPollMs: maxGap };
    writeFileSync(join(outDir, `${browserName}-unreachable.png`), await page.screenshot());

    // ---- the methods side by side on one grasp ----
    await page.click('#reset');
    await waitFor(page, () => { const s = window.graspik.state(); return s.status === 'found' && s.atEnd; }, null, 30000, 'the reset scene');
    await page.click('#compare');
    await waitFor(page, () => window.graspik.compared() !== null, null, 30000, 'the comparison');
    const cmp = await page.evaluate(() => window.graspik.compared().map((c) => ({ method: c.method, found: c.found, its: c.iterations[c.iterations.length - 1], n: c.iterations.length, lastF: c.objective[c.objective.length - 1], ms: c.ms })));
    const by = Object.fromEntries(cmp.map((c) => [c.method, c]));
    check(cmp.length === 3 && cmp.every((c) => c.found && c.lastF < 1e-5 && c.n === c.its + 1),
      `overlay: ${cmp.map((c) => `${c.method} ${c.its} iterations ${c.ms.toFixed(1)} ms`).join(', ')}`);
    check(by.fast.its * 10 < by.paper.its, `the fast solver's quadratic polish needs far fewer iterations than the paper's descent (${by.fast.its} vs ${by.paper.its})`);
    r.compare = cmp;
    // The caption says what these curves show, computed from them; the legend has its own band.
    const capText = await page.textContent('#compare-caption');
    const NAME = { paper: "the paper's method", fast: 'the fast solver', dls: 'DLS' };
    check(cmp.every((c) => capText.includes(`${NAME[c.method]} ${c.found ? 'reached ε in' : 'stopped after'} ${c.its} iteration`)) && !/no method reached/.test(capText),
      `the comparison's caption follows its curves ("${capText.slice(0, 120)}…")`);
    // Another grasp: the comparison of the old one is taken away, not left stale.
    const x0 = Number(await page.inputValue('#object input[name=x]'));
    await page.fill('#object input[name=x]', String(x0 + 20));
    await page.press('#object input[name=x]', 'Enter');
    const hid = await waitFor(page, () => document.getElementById('plot-compare').hidden && document.getElementById('compare-caption').hidden && window.graspik.compared() === null, null, 10000, 'the stale comparison hidden');
    check(hid, 'moving the object hides the old grasp\'s comparison');
    await page.click('#reset');
    await waitFor(page, () => { const s = window.graspik.state(); return s.status === 'found' && s.atEnd; }, null, 30000, 'the reset scene');

    // ---- Section V in a Web Worker, the page responsive throughout ----
    await page.fill('#experiment input[name=n]', '24');
    await page.click('#experiment button[type=submit]');
    const tE = Date.now();
    let expGap = 0, polls = 0;
    while (Date.now() - tE < 120000) {
      const t = Date.now();
      const e = await page.evaluate(() => { window.graspik.state(); return window.graspik.experiment; });
      expGap = Math.max(expGap, Date.now() - t);
      polls++;
      if (e && !e.running && (e.results || e.error)) break;
      await page.waitForTimeout(50);
    }
    const exp = await page.evaluate(() => window.graspik.experiment);
    const counts = exp.results ? Object.fromEntries(Object.entries(exp.results).map(([m, v]) => [m, v.filter((x) => x.found).length])) : {};
    check(!exp.error && exp.results && exp.results.fast.length === 24, `the worker solved 24 grasps per method (${JSON.stringify(counts)}, ${exp.wallMs ? exp.wallMs.toFixed(0) : '?'} ms; ${exp.error || 'no error'})`);
    check(exp.results && counts.fast === 24, 'the fast solver found all 24');
    check(polls > 3 && expGap < 500, `the page answered ${polls} polls while the worker ran (slowest ${expGap} ms)`);
    const shownExp = await page.isVisible('#plot-exp-iters');
    check(shownExp, 'the histograms are shown');
    r.experiment = { counts, wallMs: exp.wallMs, slowestPollMs: expGap };
    // The worker solves with the page's options: a paper's I_max of 300 caps its iterations.
    const paperMedian = (e) => { const v = e.results.paper.map((x) => x.iterations).sort((a, b) => a - b); return v[Math.floor(v.length / 2)]; };
    const median0 = paperMedian(exp);
    await page.evaluate(() => { const d = window.graspik.demo; const o = d.options(); o.maxIterations = 300; d.setOptions(o); });
    await page.click('#experiment button[type=submit]');
    await waitFor(page, () => { const e = window.graspik.experiment; return e && !e.running && (e.results || e.error); }, null, 120000, 'the experiment with I_max 300');
    const exp300 = await page.evaluate(() => window.graspik.experiment);
    const expText = await page.textContent('#exp-status');
    check(exp300.results && exp300.results.paper.every((x) => x.iterations <= 300) && paperMedian(exp300) !== median0 && /I_max 300/.test(expText) && /RX90/.test(expText),
      `Section V runs the page's options: the paper's median iterations ${median0} → ${exp300.results && paperMedian(exp300)} with I_max 300 ("${expText.slice(0, 70)}…")`);
    await page.evaluate(() => { const d = window.graspik.demo; const o = d.options(); o.maxIterations = 25000; d.setOptions(o); });
    await waitFor(page, () => window.graspik.state().status !== 'running', null, 60000, 'the solve with I_max back');
    writeFileSync(join(outDir, `${browserName}-methods.png`), await page.screenshot({ fullPage: true }));

    // ---- the pseudocode stepper: the lit line follows the paper's run ----
    const ps = await page.evaluate(async () => {
      const g = window.graspik;
      const hist = g.history();
      const n = g.demo.pseudocodeIterations();
      const text = g.demo.pseudocodeText();
      const retrialAt = Array.from(hist.retrials).filter((i) => i > 0);
      g.pseudo.goTo(1, 0);
      const lit = {};   // iteration → lines lit while stepping it, read from the DOM
      let bad = 0, steps = 0;
      const visit = () => {
        const on = [...document.querySelectorAll('#pseudo-lines li.lit')];
        if (on.length !== 1) bad++;
        const i = [...document.querySelectorAll('#pseudo-lines li')].indexOf(on[0]);
        if (on[0] && on[0].textContent !== text[i]) bad++;
        (lit[g.pseudo.iteration] ||= []).push(i);
        steps++;
      };
      visit();
      while (g.pseudo.iteration <= 21) { document.getElementById('pseudo-next').click(); visit(); }
      const r = retrialAt[0];
      if (r) { g.pseudo.goTo(r, 0); visit(); for (let k = 0; k < 60 && g.pseudo.iteration === r; k++) { document.getElementById('pseudo-next').click(); visit(); } }
      return { n, lit, bad, steps, retrialAt, cap: document.getElementById('pseudo-caption').textContent, decrement: text.indexOf('        IF (F_ant − F)/F < δ THEN retry = 1'), start: text.indexOf('    Θ_ini = StartConfiguration()') };
    });
    const decAt = Object.entries(ps.lit).filter(([, v]) => v.includes(ps.decrement)).map(([k]) => Number(k)).filter((k) => k <= 21);
    check(ps.n > 0 && ps.bad === 0 && ps.decrement > 0, `the stepper lit exactly one line of the listing at each of ${ps.steps} steps, its own text (${ps.n} iterations recorded)`);
    check(JSON.stringify(decAt) === '[10,20]', `the decrement test lit exactly on iterations 10 and 20 of the first 21 (${JSON.stringify(decAt)})`);
    const startAt = Object.entries(ps.lit).filter(([, v]) => v.includes(ps.start)).map(([k]) => Number(k));
    const wantStart = [1, ...ps.retrialAt.slice(0, 1)].filter((v, i, a) => a.indexOf(v) === i);
    check(JSON.stringify(startAt) === JSON.stringify(wantStart), `StartConfiguration lit on iteration 1 and where the recording says a retrial began (${JSON.stringify(startAt)} vs ${JSON.stringify(wantStart)})`);
    check(/the lit line has just run/.test(ps.cap), `the stepper says what its lit line is ("${ps.cap.slice(0, 80)}…")`);
    r.pseudocode = { iterations: ps.n, steps: ps.steps, retrialAt: ps.retrialAt.slice(0, 3) };
    // The fast solver's run: the stepper shows its own outline, lit from its step reports.
    await page.evaluate(() => { const d = window.graspik.demo; d.setMethod('fast', false); d.solveFromScratch(); });
    await waitFor(page, () => { const s = window.graspik.state(); return s.status !== 'running' && s.atEnd && window.graspik.pseudo.kind === 'fast'; }, null, 60000, 'the fast solve for the stepper');
    const fo = await page.evaluate(() => {
      const g = window.graspik;
      const text = g.demo.pseudocodeText();
      const n = g.demo.pseudocodeIterations();
      const dom = [...document.querySelectorAll('#pseudo-lines li')].map((li) => li.textContent);
      const inc = text.indexOf('    i = i + 1'), ret = text.indexOf('    IF F_s < ε (clear) THEN RETURN θ_s');
      const perIt = {};
      g.pseudo.goTo(1, 0);
      let steps = 0;
      const visit = () => { steps++; const on = [...document.querySelectorAll('#pseudo-lines li.lit')]; const i = [...document.querySelectorAll('#pseudo-lines li')].indexOf(on[0]); (perIt[g.pseudo.iteration] ||= []).push(on.length === 1 ? i : -1); };
      visit();
      for (let k = 0; k < 5000 && !(g.pseudo.iteration === n && g.pseudo.step === g.demo.pseudocodeLines(n).length - 1); k++) { document.getElementById('pseudo-next').click(); visit(); }
      const last = (g.demo.pseudocodeLines(n) || []).at(-1);
      return { n, text0: text[0], dom0: dom[0], domN: dom.length, textN: text.length, inc, ret, perIt, steps, found: g.state().status === 'found', lastWatch: last && last.watch, cap: document.getElementById('pseudo-caption').textContent };
    });
    const incOnce = Object.entries(fo.perIt).every(([, v]) => v.filter((x) => x === fo.inc).length === 1 && !v.includes(-1));
    check(fo.text0.startsWith('FastSolve') && fo.dom0 === fo.text0 && fo.domN === fo.textN && fo.n > 0 && incOnce && Object.keys(fo.perIt).length === fo.n,
      `after a fast solve the stepper lists the fast solver's outline and lights i = i + 1 exactly once in each of its ${fo.n} iterations (${fo.steps} lines stepped)`);
    check(fo.found && (fo.perIt[fo.n] || []).includes(fo.ret) && /The fast solver/.test(fo.cap),
      `its last iteration lights the RETURN (${JSON.stringify(fo.lastWatch)}), and the caption names the fast solver ("${fo.cap.slice(0, 60)}…")`);
    await page.evaluate(() => { const d = window.graspik.demo; d.setMethod('paper', false); d.solveFromScratch(); });
    await waitFor(page, () => { const s = window.graspik.state(); return s.status !== 'running' && s.atEnd && window.graspik.pseudo.kind === 'paper'; }, null, 120000, 'the paper solve again');

    // ---- "Where can it grasp this?": the map in a worker, painted on the table as it fills ----
    await page.fill('#reach input[name=n]', '16');
    await page.fill('#reach input[name=yaws]', '2');
    await page.fill('#reach input[name=budget]', '5');
    await page.click('#reach button[type=submit]');
    const tR = Date.now();
    let reachGap = 0, reachPolls = 0, paintedWhileRunning = Infinity;
    while (Date.now() - tR < 240000) {
      const t = Date.now();
      const q = await page.evaluate(() => { window.graspik.state(); const m = window.graspik.demo.mapCounts(); return { r: window.graspik.reach, shown: m ? Array.from(m).reduce((a, b) => a + b, 0) : 0 }; });
      reachGap = Math.max(reachGap, Date.now() - t);
      reachPolls++;
      if (q.r.running && q.shown > 0) paintedWhileRunning = Math.min(paintedWhileRunning, q.shown);
      if (q.r.done || q.r.error) break;
      await page.waitForTimeout(50);
    }
    const reach = await page.evaluate(() => { const r = window.graspik.reach; return { ...r, counts: r.counts && Array.from(r.counts), tiles: r.tiles && Array.from(r.tiles) }; });
    check(reach.done && !reach.error && reach.cells === reach.counts.reduce((a, b) => a + b, 0),
      `the map's ${reach.cells} cells solved in ${reach.wallMs && reach.wallMs.toFixed(0)} ms (found ${reach.counts && reach.counts[1]}, unreachable ${reach.counts && reach.counts[2]}, not found ${reach.counts && reach.counts[0]}, collides ${reach.counts && reach.counts[3]}; ${reach.error || 'no error'})`);
    const tilesTotal = reach.tiles ? reach.tiles.reduce((a, b) => a + b, 0) : 0;
    check(tilesTotal * 2 === reach.cells && reach.tiles[0] > 0, `one tile per place on the table, ${reach.tiles && reach.tiles[0]} of ${tilesTotal} green`);
    check(paintedWhileRunning < tilesTotal, `the map painted as it filled (${paintedWhileRunning} of ${tilesTotal} tiles shown at the first poll that saw any)`);
    check(reachPolls > 3 && reachGap < 500, `the page answered ${reachPolls} polls during the sweep (slowest ${reachGap} ms)`);
    const reachText = await page.textContent('#reach-status');
    const cold = reach.coldRetried ? `, ${reach.foundByColdRetry} by a cold retry among found cells, of ${reach.coldRetried}` : '';
    check(reach.counts && reachText.includes(`${reach.counts[1]} cells found (${reach.foundByRetry} of them by a retry from a neighbour found, after ${reach.retried} retries${cold})`)
      && reach.foundByRetry <= reach.retried && reach.foundByColdRetry <= reach.coldRetried
      && reach.foundByRetry + reach.foundByColdRetry <= reach.counts[1]
      && reachText.includes(`${reach.counts[2]} proved unreachable`) && reachText.includes(`${reach.tiles[0]} green`),
      `the map's caption follows its cells ("${reachText.slice(0, 100)}…")`);
    // A green tile is drawn green where the page says it is, and a click on it takes it.
    const tile = await page.evaluate(() => { const p = window.graspik.demo.mapTileScreen(0); return p && Array.from(p); });
    const cBox = await page.locator('#canvas').boundingBox();
    const imgMap = decodePng(await page.screenshot());
    const atMap = (x, y) => { const i = (Math.round(y) * imgMap.width + Math.round(x)) * 4; return [imgMap.data[i], imgMap.data[i + 1], imgMap.data[i + 2]]; };
    const g = tile && atMap(cBox.x + tile[0], cBox.y + tile[1]);
    check(g && g[1] > g[0] + 30 && g[1] > g[2] + 30, `a found tile is drawn green at its projection (${JSON.stringify(g)})`);
    const boxBefore = (await page.evaluate(() => window.graspik.state())).object.center;
    if (tile) {
      await page.mouse.move(cBox.x + tile[0], cBox.y + tile[1]);
      await page.mouse.down();
      await page.mouse.up();
    }
    await waitFor(page, () => { const s = window.graspik.state(); return s.status !== 'running' && s.atEnd; }, null, 30000, 'the solve at the clicked tile');
    const afterTile = await page.evaluate(() => { const s = window.graspik.state(); const m = window.graspik.demo.mapCounts(); return { s, shown: !!m }; });
    const tileMoved = Math.hypot(afterTile.s.object.center[0] - boxBefore[0], afterTile.s.object.center[1] - boxBefore[1]);
    check(afterTile.s.status === 'found' && afterTile.shown && Math.abs(afterTile.s.object.center[2] - boxBefore[2]) < 1e-3,
      `clicking a green tile moved the box ${tileMoved.toFixed(0)} mm on the table and solved it there (${afterTile.s.status}); the map still holds`);
    await page.evaluate(() => window.graspik.demo.setPoint(1, 0, 10, 5));
    await settle('the grasp point moved after the map');
    check(await page.evaluate(() => window.graspik.demo.mapCounts() === undefined), 'another grasp: the map is no longer shown');
    r.reach = { cells: reach.cells, wallMs: reach.wallMs, counts: reach.counts, slowestPollMs: reachGap };
    await page.click('#reset');
    await waitFor(page, () => { const s = window.graspik.state(); return s.status === 'found' && s.atEnd; }, null, 30000, 'the reset scene after the map');

    // ---- another model: three fingers, longer links ----
    await page.evaluate(() => {
      const spec = JSON.parse(window.graspik.demo.modelJson());
      spec.name = 'three-finger test hand';
      spec.fingers = spec.fingers.slice(0, 3);
      spec.arm[1].a = 600;
      document.getElementById('model-json').value = JSON.stringify(spec);
      document.getElementById('model-json').closest('details').open = true;
    });
    await page.click('#load-model');
    await waitFor(page, () => { const s = window.graspik.state(); return s.targets.length === 3 && s.status !== 'running' && s.atEnd; }, null, 30000, 'the three-finger solve');
    await page.waitForTimeout(300);
    s = await page.evaluate(() => window.graspik.state());
    const shot3 = await page.screenshot();
    writeFileSync(join(outDir, `${browserName}-three-finger.png`), shot3);
    const img3 = decodePng(shot3);
    const arm3 = robotAt(s, JSON.parse(await page.evaluate(() => window.graspik.demo.modelJson())), img3);
    const rows = await page.locator('#joints tbody tr:not(.group)').count();
    check(s.targets.length === 3 && s.tips.length === 3 && rows === 27, `a three-finger model loads (${s.targets.length} targets, ${rows} joint rows)`);
    check(s.status === 'found', `its opening grasp (a box made around a clear configuration) is solved: ${s.status}, ${s.iterations} iterations`);
    check(arm3.pts >= 4 && arm3.hit === arm3.pts, `and renders: robot pixels at ${arm3.hit} of ${arm3.pts} independently placed arm points`);
    // Section V on this robot: its own seeded grasps, solved with it, and said so. Same seed, so
    // the RX90's first 8 grasps are the 24-grasp run's first 8.
    await page.fill('#experiment input[name=n]', '8');
    await page.click('#experiment button[type=submit]');
    await waitFor(page, () => { const e = window.graspik.experiment; return e && !e.running && (e.results || e.error); }, null, 120000, 'the experiment on the three-finger model');
    const exp3 = await page.evaluate(() => window.graspik.experiment);
    const exp3Text = await page.textContent('#exp-status');
    const medianOf = (v) => { const w = [...v].sort((a, b) => a - b); return w[Math.floor(w.length / 2)]; };
    const m8 = { rx90: medianOf(exp.results.paper.slice(0, 8).map((x) => x.iterations)), three: exp3.results && medianOf(exp3.results.paper.map((x) => x.iterations)) };
    check(exp3.results && exp3.results.fast.length === 8 && /three-finger test hand/.test(exp3Text) && m8.three !== m8.rx90,
      `Section V runs the loaded robot: the paper's median iterations on 8 grasps ${m8.rx90} (RX90) → ${m8.three} (three-finger) ("${exp3Text.slice(0, 70)}…")`);

    // ---- UR5 + Allegro from its URDF files: picked without meshes, then STLs dropped ----
    const ROBOTS = join(root, 'robots');
    const armFile = join(ROBOTS, 'ur5/ur5.urdf');
    const handFile = join(ROBOTS, 'allegro_hand_right/allegro_hand_description_right.urdf');
    const meshDir = join(ROBOTS, 'allegro_hand_right/meshes');
    await page.setInputFiles('#robot-files', [armFile, handFile]);
    await waitFor(page, () => !document.getElementById('robot-import').hidden, null, 10000, 'the import form');
    await page.selectOption('#robot-import select[name=arm]', 'ur5.urdf');
    await page.selectOption('#robot-import select[name=hand]', 'allegro_hand_description_right.urdf');
    await page.fill('#robot-import input[name=at]', 'ee_link');
    await page.fill('#robot-import input[name=mount]', '0,0,95,0,0,0');
    await page.fill('#robot-import input[name=range]', '360');
    await page.click('#robot-import-button');
    const imported = await waitFor(page, () => { const s = window.graspik.state(); return s.targets.length === 4 && s.status !== 'running' && s.atEnd && window.graspik.model.dof === 34; }, null, 60000, 'the UR5 + Allegro solve');
    let info = await page.evaluate(() => window.graspik.model);
    const note0 = await page.textContent('#robot-note');
    check(imported && info.armDof === 6 && info.dof === 34 && info.tips.join() === 'link_3.0_tip,link_7.0_tip,link_11.0_tip,link_15.0_tip',
      `UR5 + Allegro imported from the picked files: ${info.armDof} arm joints, ${info.dof} joints, tips ${info.tips.join(', ')}`);
    check(/missing, shown as the stick figure/.test(note0), `without its STL files the note says so, not an error ("${note0.slice(0, 70)}…")`);
    await page.click('#view-robot');
    await page.waitForTimeout(400);
    const imgSticks = decodePng(await page.screenshot());
    const sSticks = await page.evaluate(() => window.graspik.state());
    // Drop the meshes on the page, as a user would.
    const stls = ['base_link.STL', 'link_0.0.STL', 'link_1.0.STL', 'link_2.0.STL', 'link_3.0.STL', 'link_3.0_tip.STL',
      'link_4.0.STL', 'link_12.0_right.STL', 'link_13.0.STL', 'link_14.0.STL', 'link_15.0.STL', 'link_15.0_tip.STL'];
    await page.evaluate(async (files) => {
      const dt = new DataTransfer();
      for (const f of files) {
        const b = await (await fetch(`robots/allegro_hand_right/meshes/${f}`)).arrayBuffer();
        dt.items.add(new File([b], f));
      }
      window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, stls);
    await waitFor(page, () => window.graspik.demo.missingMeshes().length === 0, null, 20000, 'the dropped meshes');
    await page.waitForTimeout(400);
    const note1 = await page.textContent('#robot-note');
    // The card counts the meshes the robot's links draw: the dropped files its URDFs'
    // <visual> elements name (read here from the files themselves).
    const visualMeshes = new Set();
    for (const f of [armFile, handFile]) {
      for (const v of readFileSync(f, 'utf8').matchAll(/<visual>[\s\S]*?<\/visual>/g)) {
        for (const m of v[0].matchAll(/filename="([^"]+)"/g)) visualMeshes.add(m[1].split('/').pop());
      }
    }
    const usedExpected = stls.filter((f) => visualMeshes.has(f)).length;
    check(usedExpected > 0 && new RegExp(`; ${usedExpected} meshes\\.`).test(note1), `the dropped STL files are used: ${usedExpected} of the ${stls.length} dropped are drawn by the links, and the card says "${note1.slice(note1.indexOf(';') + 2)}"`);
    s = await page.evaluate(() => window.graspik.state());
    info = await page.evaluate(() => window.graspik.model);
    const shotU = await page.screenshot();
    writeFileSync(join(outDir, `${browserName}-ur5-allegro.png`), shotU);
    const imgU = decodePng(shotU);

    // Where each mesh must be: URDF FK of the page's joint values and the mesh centroids, here.
    const values = new Map(info.jointNames.map((n, i) => [n, s.jointsDeg[i] * Math.PI / 180]));
    const arm5 = readUrdf(readFileSync(armFile, 'utf8'));
    const hand = readUrdf(readFileSync(handFile, 'utf8'));
    const I = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
    const armPoses = linkPoses(arm5, values, I);
    // The mount the form was given: 0,0,95 mm, no rotation (metres here, as URDF).
    const handBase = mul(armPoses.get('ee_link'), origin([0, 0, 0.095], [0, 0, 0]));
    const cents = meshCentroids(hand, linkPoses(hand, values, handBase), meshDir)
      .map((c) => ({ ...c, px: project(s.camera, s.viewport, c.world) }))
      .filter((c) => c.px && c.px[0] >= 0 && c.px[1] >= 0 && c.px[0] < s.viewport[0] && c.px[1] < s.viewport[1]);
    const hitU = cents.filter((c) => differsNear(imgU, box.x + c.px[0], box.y + c.px[1], 1, bg, 40));
    // A centroid may sit behind the arm's (dark) joint drums, whose colour is near the
    // background's: most, not all, must differ from it.
    check(cents.length >= 15 && hitU.length >= 0.8 * cents.length,
      `mesh pixels at ${hitU.length} of ${cents.length} mesh centroids placed by independent URDF FK and projection` +
      (hitU.length < cents.length ? ` (missed: ${cents.filter((c) => !hitU.includes(c)).map((c) => `${c.link} at ${c.px.map((v) => v.toFixed(0))}`).join(', ')})` : ''));
    // Same configuration and camera as before the drop: the meshes changed what is drawn there.
    const sameView = JSON.stringify(sSticks.camera) === JSON.stringify(s.camera) && sSticks.jointsDeg.every((v, i) => v === s.jointsDeg[i]);
    const pix = (image, p) => { const i = (Math.round(box.y + p[1]) * image.width + Math.round(box.x + p[0])) * 4; return [image.data[i], image.data[i + 1], image.data[i + 2]]; };
    const changed = cents.filter((c) => { const a = pix(imgSticks, c.px), b = pix(imgU, c.px); return Math.abs(a[0] - b[0]) + Math.abs(a[1] - b[1]) + Math.abs(a[2] - b[2]) > 40; });
    check(sameView && changed.length * 2 > cents.length, `the dropped meshes are drawn: the picture changed at ${changed.length} of ${cents.length} mesh centroids (same view and joints: ${sameView})`);
    // Its long joint names (link_11.0_tip/contact_roll) and the import form keep to their cards.
    const urFaults = await layoutProblems(page);
    check(urFaults.length === 0, `layout with the UR5 + Allegro and the import form: nothing past its card (${urFaults.slice(0, 3).join('; ') || 'none'})`);
    // The tips on their targets, then a drag and a re-converge.
    check(s.status === 'found' && s.solution.found && s.collision.note === null && s.collision.colliding.length === 0,
      `its opening grasp is solved without collisions: ${s.status}, ${s.solution && s.solution.iterations} iterations, clearance ${s.solution && s.solution.clearanceMm} mm${s.collision.note ? ` (${s.collision.note})` : ''}`);
    // A grasp point on a face the camera sees (one on a face turned away cannot be picked).
    const eyeU = (() => { const c = s.camera, y = c.yawDeg * Math.PI / 180, p = c.pitchDeg * Math.PI / 180;
      return c.target.map((v, i) => v + c.distance * [Math.cos(p) * Math.cos(y), Math.cos(p) * Math.sin(y), Math.sin(p)][i]); })();
    const kU = Math.max(0, s.targets.findIndex((t) => t.normal.reduce((a, n, i) => a + n * (eyeU[i] - t.pos[i]), 0) > 0));
    const beforeU = s.targets[kU];
    const fromU = await page.evaluate((kk) => window.graspik.pointScreen(kk, 0, 0), kU);
    const toU = await page.evaluate((kk) => window.graspik.pointScreen(kk, 12, 8), kU);
    await page.mouse.move(box.x + fromU[0], box.y + fromU[1]);
    await page.mouse.down();
    for (let i = 1; i <= 10; i++) {
      await page.mouse.move(box.x + fromU[0] + ((toU[0] - fromU[0]) * i) / 10, box.y + fromU[1] + ((toU[1] - fromU[1]) * i) / 10);
      await page.waitForTimeout(30);
    }
    const midU = await page.evaluate(() => window.graspik.state());
    await page.mouse.up();
    const convU = await waitFor(page, () => { const s = window.graspik.state(); return !s.dragging && s.status !== 'running' && s.atEnd; }, null, 60000, 'the UR5 + Allegro re-solve');
    s = await page.evaluate(() => window.graspik.state());
    const movedU = Math.hypot(...s.targets[kU].pos.map((v, i) => v - beforeU.pos[i]));
    check(midU.dragging && movedU > 3, `grasp point ${kU + 1} dragged ${movedU.toFixed(1)} mm`);
    check(convU && s.status === 'found' && s.solution.fingers[kU].positionMm < 1.0,
      `UR5 + Allegro re-converged after the drag: ${s.status}, ${s.solution && s.solution.iterations} iterations, fingertip ${s.solution && s.solution.fingers[kU].positionMm.toFixed(3)} mm from its target`);
    writeFileSync(join(outDir, `${browserName}-ur5-allegro-dragged.png`), await page.screenshot());
    // The Grasp view frames the hand and the box with room around them (framed tighter, the
    // fingers filled the picture and hid the points they touch).
    await page.click('#view-grasp');
    await page.waitForTimeout(300);
    s = await page.evaluate(() => window.graspik.state());
    const gpx = [...s.targets, ...s.tips].map((t) => project(s.camera, s.viewport, t.pos));
    const [vw, vh] = s.viewport;
    const inside = gpx.every((p) => p && p[0] > 0.05 * vw && p[0] < 0.95 * vw && p[1] > 0.05 * vh && p[1] < 0.95 * vh);
    const spanX = Math.max(...gpx.map((p) => p[0])) - Math.min(...gpx.map((p) => p[0]));
    const spanY = Math.max(...gpx.map((p) => p[1])) - Math.min(...gpx.map((p) => p[1]));
    check(inside && spanX < 0.8 * vw && spanY < 0.8 * vh, `the Grasp view leaves room around the hand: its points and fingertips span ${(100 * spanX / vw).toFixed(0)}% × ${(100 * spanY / vh).toFixed(0)}% of the view, all 5% inside its edges`);
    // The built-in example loads the same robot and all its meshes by itself.
    await page.selectOption('#robot-example', 'ur5-allegro');
    await page.click('#robot-load-example');
    await waitFor(page, () => !window.graspik.robot.busy && window.graspik.robot.loaded === 'UR5 + Allegro', null, 30000, 'the example');
    const exErr = await page.evaluate(() => window.graspik.robot.lastError);
    const exMissing = await page.evaluate(() => window.graspik.demo.missingMeshes().length);
    check(!exErr && exMissing === 0, `the built-in "UR5 + Allegro" example loads with every mesh (${exErr || 'no error'})`);
    // A bad URDF is an error naming the element; the robot shown stays.
    await page.evaluate(() => {
      const dt = new DataTransfer();
      dt.items.add(new File(['<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="nowhere"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'], 'bad.urdf'));
      window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    });
    await page.waitForTimeout(300);
    const badErr = await page.evaluate(() => window.graspik.robot.lastError);
    const still = await page.evaluate(() => window.graspik.model.dof);
    check(/^bad\.urdf: /.test(badErr || '') && /joint "j"/.test(badErr || '') && /nowhere/.test(badErr || '') && still === 34, `a bad URDF is refused by name, its file named ("${(badErr || '').slice(0, 80)}"), the robot stays`);
    // A file that is not XML: the file's name and the reader's line and column.
    await page.evaluate(() => {
      const dt = new DataTransfer();
      dt.items.add(new File(['this is not a robot'], 'junk.urdf'));
      window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    });
    await page.waitForTimeout(300);
    const junkErr = await page.evaluate(() => window.graspik.robot.lastError) || '';
    const junkNote = await page.textContent('#robot-note');
    check(/^junk\.urdf: /.test(junkErr) && /line 1 column 1/.test(junkErr) && junkNote === junkErr, `a non-XML .urdf names the file and the place ("${junkErr.slice(0, 90)}"), in the card's note too`);
    // A bad mount in the form replaces the older error in the note.
    await page.selectOption('#robot-import select[name=arm]', 'ur5.urdf');
    await page.selectOption('#robot-import select[name=hand]', 'allegro_hand_description_right.urdf');
    await page.fill('#robot-import input[name=mount]', '1,2');
    await page.click('#robot-import-button');
    await page.waitForTimeout(200);
    const mountNote = await page.textContent('#robot-note');
    check(/mount: six numbers/.test(mountNote) && !/junk|not well-formed/.test(mountNote), `a bad mount's error replaces the older one in the note ("${mountNote.slice(0, 80)}")`);

    // A four-finger hand of our own without contact spheres (tests/browser/fixtures), on the
    // UR5 at ee_link with mount 0,0,20,0,90,0: it opens on a solved grasp, its points apart
    // on the box's faces, above the table and inside the view.
    await page.setInputFiles('#robot-files', [armFile, join(root, 'tests/browser/fixtures/four_finger_hand.urdf')]);
    await page.selectOption('#robot-import select[name=arm]', 'ur5.urdf');
    await page.selectOption('#robot-import select[name=hand]', 'four_finger_hand.urdf');
    await page.fill('#robot-import input[name=at]', 'ee_link');
    await page.fill('#robot-import input[name=mount]', '0,0,20,0,90,0');
    await page.fill('#robot-import input[name=range]', '');
    await page.click('#robot-import-button');
    const ffOk = await waitFor(page, () => { const s = window.graspik.state(); return window.graspik.robot.loaded === 'ur5.urdf + four_finger_hand.urdf' && s.status !== 'running' && s.atEnd; }, null, 60000, 'the four-finger hand');
    s = await page.evaluate(() => window.graspik.state());
    info = await page.evaluate(() => window.graspik.model);
    const ffErr = await page.evaluate(() => window.graspik.robot.lastError);
    const gaps = [];
    for (let a = 0; a < s.targets.length; a++) for (let b = a + 1; b < s.targets.length; b++) gaps.push(Math.hypot(...s.targets[a].pos.map((v, i) => v - s.targets[b].pos[i])));
    const tableTop = s.collision.table.center[2] + s.collision.table.half[2];
    const ffPx = s.targets.map((t) => project(s.camera, s.viewport, t.pos));
    const inView = ffPx.every((p) => p && p[0] >= 0 && p[1] >= 0 && p[0] < s.viewport[0] && p[1] < s.viewport[1]);
    check(ffOk && !ffErr && info.tips.join() === 'f0_tip,f1_tip,f2_tip,f3_tip' && !info.jointNames.some((n) => /contact_/.test(n)),
      `our own four-finger hand without contact spheres imports on the UR5 (tips ${info.tips.join(', ')}; ${ffErr || 'no error'})`);
    check(s.status === 'found' && s.solution.found && s.collision.colliding.length === 0,
      `its opening grasp is solved before it is shown: ${s.status}, ${s.solution && s.solution.iterations} iterations`);
    check(s.targets.length === 4 && Math.min(...gaps) >= 12 && s.targets.every((t) => t.pos[2] >= tableTop - 1e-3) && inView,
      `its four grasp points are distinct (closest ${Math.min(...gaps).toFixed(1)} mm apart), on or above the table top (${tableTop.toFixed(0)} mm) and inside the view`);
    const shownJson = JSON.parse(await page.inputValue('#model-json'));
    check(shownJson.name === info.name && shownJson.tips.join() === info.tips.join(), `the model card shows the robot loaded ("${shownJson.name}"), not an earlier one`);
    writeFileSync(join(outDir, `${browserName}-four-finger.png`), await page.screenshot());

    // And back to the paper's robot, with its opening scene.
    await page.selectOption('#robot-example', 'rx90-mai');
    await page.click('#robot-load-example');
    const back = await waitFor(page, () => { const s = window.graspik.state(); return !window.graspik.robot.busy && window.graspik.model.dof === 34 && window.graspik.model.armDof === 6 && s.status === 'found' && s.atEnd && !window.graspik.model.tips.some(Boolean); }, null, 60000, 'the RX90 + MA-I example');
    const backName = await page.evaluate(() => window.graspik.model.name);
    check(back && /RX90/.test(backName), `the built-in RX90 + MA-I example loads again and its opening grasp is solved (${backName})`);
    // No trace of the UR5 + Allegro: its meshes are not counted for the RX90, the title follows.
    const noteBack = await page.textContent('#robot-note');
    const titleBack = await page.title();
    check(/no meshes \(stick figure\)/.test(noteBack) && !/ 1 fingers| 1 arm joints/.test(noteBack) && /RX90/.test(titleBack) && !/Allegro/.test(titleBack),
      `switching back leaves no trace: "${noteBack.slice(0, 90)}", title "${titleBack}"`);
    // The camera is the RX90's opening view again, not the UR5's (its base was cut off).
    const camBack = (await page.evaluate(() => window.graspik.state())).camera;
    const sameCam = ['distance', 'yawDeg', 'pitchDeg'].every((k) => Math.abs(camBack[k] - cam0[k]) < 1e-3) && camBack.target.every((v, i) => Math.abs(v - cam0.target[i]) < 1e-3);
    check(sameCam, `switching back resets the camera to the opening view (distance ${camBack.distance.toFixed(0)} vs ${cam0.distance.toFixed(0)} mm)`);

    // Layout at 1400×860 after everything above (Section V's histograms, the comparison, the
    // robot form shown, the UR5 + Allegro's joint names seen earlier).
    const deskFaults = await layoutProblems(page);
    check(deskFaults.length === 0, `layout at 1400×860: no element past its card, no plot label clipped (${deskFaults.slice(0, 3).join('; ') || 'none'})`);

    // ---- a 390×844 phone, touch ----
    const phone = await browser.newPage({ viewport: { width: 390, height: 844 }, deviceScaleFactor: 1, isMobile: true, hasTouch: true });
    phone.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    await phone.goto(`${url}?backend=${browserName}`, { waitUntil: 'load' });
    await waitFor(phone, () => window.graspik && window.graspik.ready && window.graspik.state().status === 'found' && window.graspik.state().atEnd, null, 90000, 'the phone page');
    const ph = await phone.evaluate(() => {
      const panel = document.getElementById('panel');
      const visible = (sel) => { const e = document.querySelector(sel); return !!e && getComputedStyle(e).display !== 'none' && e.getBoundingClientRect().width > 0; };
      return {
        panelInnerScroll: panel.scrollHeight - panel.clientHeight,
        pageScroll: document.scrollingElement.scrollHeight - window.innerHeight,
        panelHeight: panel.getBoundingClientRect().height,
        viewHeight: document.getElementById('view').getBoundingClientRect().height,
        touchHint: visible('.hint .touch'), mouseHint: visible('.hint .mouse'),
      };
    });
    check(ph.panelInnerScroll <= 1 && ph.pageScroll > 0 && ph.panelHeight > ph.viewHeight,
      `on a phone the panel scrolls with the page (inner scroll ${ph.panelInnerScroll} px, page ${ph.pageScroll} px taller than the screen, panel ${ph.panelHeight.toFixed(0)} px under a ${ph.viewHeight.toFixed(0)} px view)`);
    check(ph.touchHint && !ph.mouseHint, `a touch screen gets touch instructions (touch hint shown: ${ph.touchHint}, mouse hint shown: ${ph.mouseHint})`);
    const phoneFaults = await layoutProblems(phone);
    check(phoneFaults.length === 0, `layout at 390×844: no element past its card, no plot label clipped (${phoneFaults.slice(0, 3).join('; ') || 'none'})`);
    writeFileSync(join(outDir, `${browserName}-phone.png`), await phone.screenshot());
    await phone.close();

    const panics = logs.filter((l) => /panicked|pageerror/.test(l));
    check(panics.length === 0, `no panics or page errors (${panics.slice(0, 2).join(' | ')})`);
  } catch (e) {
    check(false, `${browserName}: ${e.message}`);
  } finally {
    writeFileSync(join(outDir, `${browserName}-console.log`), logs.join('\n'));
    await browser.close();
  }
  results[browserName] = r;
}

const server = opt('url') ? null : await serve();
const url = opt('url', `http://127.0.0.1:${port}/`);
if (!existsSync(join(root, 'web/pkg/graspik.js'))) {
  console.log('web/pkg is missing: run web/build.sh first');
  process.exit(1);
}
try {
  for (const b of which === 'both' ? ['webgl', 'webgpu'] : [which]) await runBackend(b, url);
} finally {
  if (server) server.kill();
}
writeFileSync(join(outDir, 'results.json'), JSON.stringify(results, null, 2));
console.log('\n' + JSON.stringify(results));
console.log(failures ? `\n${failures} check(s) failed` : '\nall browser checks passed');
process.exit(failures ? 1 : 0);
