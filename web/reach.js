// The page side of "Where can it grasp this?": asks the demo for the sweep of the current grasp
// over the table (Demo.reachRequest), runs it in a worker (reach.worker.js), paints the cells
// on the table as they come (Demo.paintMap) and says what the map shows, computed from its
// cells. A click on a tile (handled by the demo) moves the box there and solves. The state
// stays in `window.graspik.reach` for the tests.

const CODES = { notFound: 0, found: 1, unreachable: 2, collides: 3 };

/** Wires the map card; `api` is window.graspik. */
export function attachReach($, api) {
  const form = $('reach');
  const status = $('reach-status');
  let worker = null;
  api.reach = { running: false, done: false, error: null };
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    const n = Number(form.n.value), yaws = Number(form.yaws.value), budgetMs = Number(form.budget.value);
    if (!(Number.isInteger(n) && n >= 2 && n <= 200) || !(Number.isInteger(yaws) && yaws >= 1 && yaws <= 36)
      || !(budgetMs > 0 && budgetMs <= 1000)) {
      status.textContent = 'cells a side must be a whole number from 2 to 200, yaws from 1 to 36, the budget from 0 to 1000 ms';
      return;
    }
    const demo = api.demo;
    let request;
    try {
      request = demo.reachRequest(n, yaws);
    } catch (err) {
      status.textContent = err.message;
      return;
    }
    if (worker) worker.terminate();
    worker = new Worker(new URL('./reach.worker.js', import.meta.url), { type: 'module' });
    const collisions = request.scene !== null && request.scene !== undefined;
    const t0 = performance.now();
    api.reach = { running: true, done: false, error: null, n, yaws, budgetMs, collisions, startedAt: t0, paints: 0, slowestPaintMs: 0 };
    demo.clearMap();
    let map = null;
    let lastPaint = 0;
    const paint = (force) => {
      const now = performance.now();
      if (!map || (!force && now - lastPaint < 100)) return;
      lastPaint = now;
      const t = performance.now();
      demo.paintMap(map.x, map.y, map.yawDeg, map.status, map.joints);
      const ms = performance.now() - t;
      api.reach.paints++;
      api.reach.slowestPaintMs = Math.max(api.reach.slowestPaintMs, ms);
    };
    worker.onmessage = (m) => {
      const d = m.data;
      if (d.type === 'start') {
        const cells = d.shape.reduce((a, b) => a * b, 1);
        const dof = demo.modelInfo().dof;
        map = { x: d.x, y: d.y, yawDeg: d.yawDeg, cells, dof, solved: 0,
          status: new Uint8Array(cells).fill(255), joints: new Float32Array(cells * dof).fill(NaN) };
        status.textContent = `sweeping ${d.x.length} × ${d.y.length} cells × ${d.yawDeg.length} yaws…`;
      } else if (d.type === 'cells') {
        for (const c of d.cells) {
          map.status[c.i] = c.status;
          if (c.joints) map.joints.set(c.joints, c.i * map.dof);
        }
        map.solved = d.solved;
        paint(false);
        status.textContent = `${d.solved} of ${map.cells} cells solved…`;
      } else if (d.type === 'done') {
        paint(true);
        const wallMs = performance.now() - t0;
        const tiles = demo.mapCounts();
        api.reach = { ...api.reach, running: false, done: true, counts: d.counts, tiles, wallMs, workerMs: d.ms, cells: map.cells };
        status.textContent = caption(map, d.counts, tiles, wallMs, api.reach);
      } else if (d.type === 'error') {
        api.reach = { ...api.reach, running: false, error: d.message };
        status.textContent = `the sweep failed: ${d.message}`;
      }
    };
    worker.onerror = (err) => {
      api.reach = { ...api.reach, running: false, error: String(err.message || err) };
      status.textContent = `the worker failed: ${err.message || err}`;
    };
    worker.postMessage({ modelJson: demo.modelJson(), request, budgetMs, chunk: 40 });
  });
  $('reach-clear').addEventListener('click', () => {
    if (worker) worker.terminate();
    worker = null;
    api.demo.clearMap();
    api.reach = { running: false, done: false, error: null };
    status.textContent = 'No map shown.';
  });
}

/** What the map shows, in words computed from its cells. */
function caption(map, counts, tiles, wallMs, r) {
  const [notFound, found, unreachable, collides] = [CODES.notFound, CODES.found, CODES.unreachable, CODES.collides].map((c) => counts[c]);
  const t = tiles || [0, 0, 0, 0];
  const where = `${map.x.length} × ${map.y.length} places on the table × ${map.yawDeg.length} yaw${map.yawDeg.length > 1 ? 's' : ''}`;
  return `${where} (${map.cells} cells) in ${(wallMs / 1000).toFixed(1)} s by the fast solver, ` +
    `${r.budgetMs} ms a cell, the hand kept out of the box${r.collisions ? ' and the robot off the table and the obstacle' : ' (the table and the obstacle not checked: collisions are off)'}: ` +
    `${found} cells found, ${unreachable} proved unreachable, ${notFound} not found within the budget` +
    `, ${collides} reach only through a collision. ` +
    `Tiles: ${t[0]} green (found at some yaw), ${t[1]} grey (unreachable at every yaw), ${t[2]} amber (not found)` +
    `, ${t[3]} red (reach only through a collision). Click a tile to move the box there.`;
}
