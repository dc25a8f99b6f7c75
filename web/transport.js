// The playback controls: first / back / play-pause / forward / last, the speed slider and the
// scrubber over the recorded iterations.

const svg = (d) => `<svg viewBox="0 0 16 16" width="14" height="14" aria-hidden="true"><path d="${d}" fill="currentColor"/></svg>`;
const ICON = {
  start: svg('M3 3h2v10H3zM13 3v10L6 8z'),
  back: svg('M12 3v10L5 8z'),
  play: svg('M4 2.5v11L13.5 8z'),
  pause: svg('M3.5 3h3v10h-3zM9.5 3h3v10h-3z'),
  fwd: svg('M4 3v10l7-5zM11.5 3h2v10h-2z'),
  end: svg('M3 3v10l7-5zM11 3h2v10h-2z'),
};

/** How the page names each method in its sentences. */
export const METHOD_NAME = { paper: "the paper's method", fast: 'the fast solver', dls: 'DLS' };

/** "1 iteration", "2 iterations", "2 meshes" (`many` when the plural is not `one` + s). */
export const count = (n, one, many = `${one}s`) => `${n} ${n === 1 ? one : many}`;

/** 1st, 2nd, 3rd, 4th, …, 11th, 12th, 13th, 21st. */
export function ordinal(n) {
  const t = n % 100;
  const s = t >= 11 && t <= 13 ? 'th' : ({ 1: 'st', 2: 'nd', 3: 'rd' }[n % 10] || 'th');
  return `${n}${s}`;
}

// Speed slider: 0..99 → 1..3000 it/s (log), 100 → live.
const speedOf = (s) => (s >= 100 ? Infinity : Math.round(Math.pow(10, (s / 99) * Math.log10(3000))));
const sliderOf = (its) => (Number.isFinite(its) ? Math.round((Math.log10(Math.max(its, 1)) / Math.log10(3000)) * 99) : 100);

/**
 * Wires the transport to `demo`; `state()` returns the latest DemoState. Returns
 * `{ key(action), refresh(state) }`: keyboard actions and the per-panel-refresh update.
 */
export function attachTransport($, demo, state) {
  $('to-start').innerHTML = ICON.start;
  $('step-back').innerHTML = ICON.back;
  $('play').innerHTML = ICON.play;
  $('step-fwd').innerHTML = ICON.fwd;
  $('to-end').innerHTML = ICON.end;
  const speed = $('speed');
  const setSpeedLabel = () => {
    const s = speedOf(Number(speed.value));
    $('speed-label').textContent = Number.isFinite(s) ? `${s} it/s` : 'live';
    $('speed-label').title = Number.isFinite(s) ? 'iterations shown per second' : 'follow the solver as it runs';
    demo.setSpeed(Number.isFinite(s) ? s : 0);
  };
  speed.value = String(sliderOf(250));
  speed.addEventListener('input', setSpeedLabel);
  setSpeedLabel();
  const toggle = () => {
    const s = state();
    if (s.playing && !s.atEnd) demo.pause(); else demo.play();
  };
  $('play').addEventListener('click', toggle);
  $('step-back').addEventListener('click', () => demo.stepFrames(-1));
  $('step-fwd').addEventListener('click', () => demo.stepFrames(1));
  $('to-start').addEventListener('click', () => demo.seek(0));
  // To the last frame: a finished run stays there (its answer shown); a running one follows
  // the solver live.
  $('to-end').addEventListener('click', () => { demo.seek(1e12); if (state().status === 'running') demo.play(); });
  $('scrub').addEventListener('input', (e) => demo.seek(Number(e.target.value)));

  return {
    key(action) {
      if (action === 'play') toggle();
      if (action === 'back') demo.stepFrames(-1);
      if (action === 'forward') demo.stepFrames(1);
    },
    refresh(s) {
      const playing = s.playing && !s.atEnd && s.frame + 1 < s.frames;
      if ($('play').dataset.on !== String(playing)) {
        $('play').dataset.on = String(playing);
        $('play').innerHTML = playing ? ICON.pause : ICON.play;
      }
      const scrub = $('scrub');
      scrub.max = String(Math.max(0, s.frames - 1));
      if (document.activeElement !== scrub) scrub.value = String(s.frame);
      $('scrub-label').textContent = `iteration ${s.shownIteration} / ${s.iterations}` + (s.stride > 1 ? ` (every ${ordinal(s.stride)} kept)` : '');
      // A long run replays faster than the slider's speed, so that it ends within maxReplayS.
      const capped = s.speed !== null && s.replaySpeed !== null && s.replaySpeed > s.speed;
      const label = capped ? `${Math.round(s.replaySpeed).toLocaleString('en-US')} it/s` : s.speed === null ? 'live' : `${Math.round(s.speed)} it/s`;
      if ($('speed-label').textContent !== label) {
        $('speed-label').textContent = label;
        $('speed-label').title = capped
          ? `sped up from ${Math.round(s.speed)} it/s: ${count(s.iterations, 'iteration')} replay in at most ${s.maxReplayS} s (⏮ and the scrubber reach every frame)`
          : s.speed === null ? 'follow the solver as it runs' : 'iterations shown per second';
      }
      $('moved').textContent = s.moves.length ? `moved: ${s.moves.map((m) => m.name.replace(/^finger (\d+) /, 'f$1 ')).join(', ')}`
        : s.frame === 0 ? 'start configuration'
          : s.method === 'paper' ? '' : `${METHOD_NAME[s.method]}: every joint at once`;
    },
  };
}
