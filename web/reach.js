// The page side of "Where can it grasp this?": asks the demo for the sweep of the current grasp
// over the table (Demo.reachRequest), runs it in one worker a core (reach.worker.js), each its own yaws, paints the cells
// on the table as they come (Demo.paintMap) and says what the map shows, computed from its
// cells. A click on a tile (handled by the demo) moves the box there and solves. The state
// stays in `window.graspik.reach` for the tests.

const CODES = { notFound: 0, found: 1, unreachable: 2, collides: 3 };

/** Wires the map card; `api` is window.graspik. */
export function attachReach($, api) {
  const form = $('reach');
  const status = $('reach-status');
  let workers = [];
  const stop = () => {
    for (const w of workers) w.terminate();
    workers = [];
  };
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
    stop();
    // One worker a core (the main thread keeps drawing), each its own slabs (yaws) of the map.
    const slabs = yaws;
    const count = Math.max(1, Math.min(slabs, navigator.hardwareConcurrency || 1, 8));
    const collisions = request.scene !== null && request.scene !== undefined;
    const t0 = performance.now();
    api.reach = { running: true, done: false, error: null, n, yaws, budgetMs, collisions, workers: count, startedAt: t0, paints: 0, slowestPaintMs: 0 };
    demo.clearMap();
    let map = null;
    let lastPaint = 0;
    let finished = 0;
    let retried = 0, foundByRetry = 0, coldRetried = 0, foundByColdRetry = 0;
    const solved = new Array(count).fill(0);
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
    const fail = (message) => {
      stop();
      api.reach = { ...api.reach, running: false, error: message };
      status.textContent = `the sweep failed: ${message}`;
    };
    const onmessage = (w) => (m) => {
      const d = m.data;
      if (d.type === 'start') {
        if (map) return;
        const cells = d.shape.reduce((a, b) => a * b, 1);
        const dof = demo.modelInfo().dof;
        map = { x: d.x, y: d.y, yawDeg: d.yawDeg, cells, dof,
          status: new Uint8Array(cells).fill(255), joints: new Float32Array(cells * dof).fill(NaN) };
        status.textContent = `sweeping ${d.x.length} × ${d.y.length} cells × ${d.yawDeg.length} yaws in ${count} worker${count > 1 ? 's' : ''}…`;
      } else if (d.type === 'cells') {
        for (const c of d.cells) {
          map.status[c.i] = c.status;
          if (c.joints) map.joints.set(c.joints, c.i * map.dof);
        }
        solved[w] = d.solved;
        paint(false);
        status.textContent = `${solved.reduce((a, b) => a + b, 0)} of ${map.cells} cells solved…`;
      } else if (d.type === 'done') {
        finished++;
        retried += d.retried;
        foundByRetry += d.foundByRetry;
        coldRetried += d.coldRetried;
        foundByColdRetry += d.foundByColdRetry;
        if (finished < count) return;
        paint(true);
        const wallMs = performance.now() - t0;
        const tiles = demo.mapCounts();
        // Counted here from the cells every worker sent, not by any one worker.
        const counts = [0, 0, 0, 0];
        for (const c of map.status) if (c < 4) counts[c]++;
        workers = [];
        api.reach = { ...api.reach, running: false, done: true, counts, tiles, wallMs, cells: map.cells, retried, foundByRetry, coldRetried, foundByColdRetry };
        status.textContent = caption(map, counts, tiles, wallMs, api.reach);
      } else if (d.type === 'error') {
        fail(d.message);
      }
    };
    const modelJson = demo.modelJson();
    for (let w = 0; w < count; w++) {
      const worker = new Worker(new URL('./reach.worker.js', import.meta.url), { type: 'module' });
      worker.onmessage = onmessage(w);
      worker.onerror = (err) => fail(`a worker failed: ${err.message || err}`);
      const first = Math.floor((w * slabs) / count), end = Math.floor(((w + 1) * slabs) / count);
      const part = { ...request, grid: { ...request.grid, slabs: [first, end] } };
      worker.postMessage({ modelJson, request: part, budgetMs, chunk: 40 });
      workers.push(worker);
    }
  });
  $('reach-clear').addEventListener('click', () => {
    stop();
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
  return `${where} (${map.cells} cells) in ${(wallMs / 1000).toFixed(1)} s by the fast solver in ${r.workers} worker${r.workers > 1 ? 's' : ''}, ` +
    `${r.budgetMs} ms a cell, the hand kept out of the box${r.collisions ? ' and the robot off the table and the obstacle' : ' (the table and the obstacle not checked: collisions are off)'}: ` +
    `${found} cells found (${r.foundByRetry} of them by a retry from a neighbour found, after ${r.retried} retries` +
    `${r.coldRetried ? `, ${r.foundByColdRetry} by a cold retry among found cells, of ${r.coldRetried}` : ''}), ` +
    `${unreachable} proved unreachable, ${notFound} not found within the budget` +
    `, ${collides} reach only through a collision. ` +
    `Tiles: ${t[0]} green (found at some yaw), ${t[1]} grey (unreachable at every yaw), ${t[2]} amber (not found)` +
    `, ${t[3]} red (reach only through a collision). Click a tile to move the box there.`;
}
