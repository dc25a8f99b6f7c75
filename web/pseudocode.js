// The pseudocode stepper: the paper's Section IV algorithm beside the robot (or, when the fast
// solver ran, its own outline), the line that has just run lit, stepped line by line, played
// or scrubbed by iteration, with the values the line used. The lines come from the solver's own
// step reports of the run (Demo.pseudocodeLines), not from a simulation; the robot shows the
// recorded configuration before the iteration's moves and after them. State in
// `window.graspik.pseudo` for the tests.

// The line after which the robot shows the iteration's result: the paper's END FOR (every
// move made), the fast solver's step kept or not.
const AFTER = { paper: 12, fast: 8 };
const NOTHING = 'Solve with the paper\'s method or the fast solver to step through its run here.';

/** Wires the stepper card; `api` is window.graspik. */
export function attachPseudocode($, api) {
  const demo = api.demo;
  const list = $('pseudo-lines');
  const caption = $('pseudo-caption');
  const scrub = $('pseudo-scrub');
  const watch = $('pseudo-watch').querySelector('tbody');
  let items = [];
  let listed = '';
  const relist = () => {
    const text = demo.pseudocodeText();
    if (text.join('\n') === listed) return;
    listed = text.join('\n');
    list.innerHTML = '';
    items = text.map((t) => {
      const li = document.createElement('li');
      li.textContent = t;
      list.appendChild(li);
      return li;
    });
  };
  relist();
  const st = { n: 0, it: 1, k: 0, lines: null, timer: null, run: null, kind: 'none' };
  api.pseudo = { iteration: 0, line: null, watch: [], trial: 0, lit: [], kind: 'none' };

  const load = (it) => { st.it = it; st.lines = demo.pseudocodeLines(it) || null; };
  const show = () => {
    for (const li of items) li.classList.remove('lit');
    if (!st.lines || !st.lines.length) {
      caption.textContent = NOTHING;
      watch.innerHTML = '';
      Object.assign(api.pseudo, { iteration: 0, step: 0, line: null, watch: [], trial: 0, lit: [] });
      return;
    }
    const run = st.lines[st.k];
    items[run.line].classList.add('lit');
    watch.innerHTML = '';
    for (const [name, value] of run.watch) {
      const tr = document.createElement('tr');
      tr.innerHTML = '<td></td><td class="mono"></td>';
      tr.children[0].textContent = name;
      tr.children[1].textContent = value;
      watch.appendChild(tr);
    }
    // The configuration before the iteration's moves until they have all run, after them then.
    const done = st.lines.findIndex((l) => l.line === AFTER[st.kind]);
    const after = done >= 0 && st.k >= done;
    demo.seek(after ? st.it : st.it - 1);
    const shown = st.kind === 'fast' ? 'the best configuration of the race' : 'the configuration';
    caption.textContent = `${st.kind === 'fast' ? 'The fast solver' : 'The paper\'s method'}, iteration ${st.it} of ${st.n}, ` +
      `trial ${run.trial}: the lit line has just run (step ${st.k + 1} of the ${st.lines.length} lines this iteration ran). ` +
      `The robot shows ${shown} ${after ? 'after' : 'before'} iteration ${st.it}.`;
    scrub.value = String(st.it);
    Object.assign(api.pseudo, { kind: st.kind, iteration: st.it, step: st.k, line: run.line, watch: run.watch, trial: run.trial,
      lit: items.map((li, i) => (li.classList.contains('lit') ? i : -1)).filter((i) => i >= 0) });
  };
  const stop = () => { if (st.timer) clearInterval(st.timer); st.timer = null; $('pseudo-play').textContent = 'play'; };
  const next = () => {
    if (!st.lines) return false;
    if (st.k + 1 < st.lines.length) st.k++;
    else if (st.it < st.n) { load(st.it + 1); st.k = 0; }
    else return false;
    show();
    return true;
  };
  const back = () => {
    if (!st.lines) return;
    if (st.k > 0) st.k--;
    else if (st.it > 1) { load(st.it - 1); st.k = st.lines.length - 1; }
    show();
  };
  const goTo = (it, k = 0) => { stop(); demo.pause(); load(Math.max(1, Math.min(st.n, it))); st.k = Math.max(0, Math.min(k, (st.lines || []).length - 1)); show(); };
  $('pseudo-next').addEventListener('click', () => { stop(); demo.pause(); next(); });
  $('pseudo-back').addEventListener('click', () => { stop(); demo.pause(); back(); });
  $('pseudo-play').addEventListener('click', () => {
    if (st.timer) { stop(); return; }
    demo.pause();
    $('pseudo-play').textContent = 'pause';
    st.timer = setInterval(() => { if (!next()) stop(); }, 120);
  });
  scrub.addEventListener('input', () => goTo(Number(scrub.value)));
  api.pseudo.goTo = goTo;
  // A new paper run (or none): start again from its first line.
  return {
    refresh() {
      const n = demo.pseudocodeIterations();
      // A run is known by its first iteration's lines (the same while it grows).
      const run = n ? JSON.stringify(demo.pseudocodeLines(1)) : '';
      if (n === st.n && run === st.run) return;
      const fresh = run !== st.run;
      st.n = n; st.run = run;
      if (fresh) { stop(); st.kind = demo.pseudocodeKind(); relist(); }
      scrub.max = String(Math.max(1, n));
      if (fresh || !st.lines) { load(1); st.k = 0; }
      if (!st.timer && fresh) {
        const whose = st.kind === 'fast' ? 'The fast solver\'s run (its own outline, not the paper\'s algorithm)' : 'The paper\'s run';
        caption.textContent = n ? `${whose}: ${n} iterations recorded. Step, play or scrub.` : NOTHING;
        for (const li of items) li.classList.remove('lit');
        watch.innerHTML = '';
      }
      api.pseudo.iterations = n;
      api.pseudo.kind = st.kind;
    },
  };
}
