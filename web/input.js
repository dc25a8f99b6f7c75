// Pointer, touch, wheel and keyboard input on the canvas, forwarded to the Demo (which does the
// picking, dragging and camera maths in wasm). Two pointers make a pinch: zoom and pan.

/** Wires `canvas` to `demo`. `onKey(action)` gets 'play', 'back' and 'forward' from the keys. */
export function attachInput(canvas, demo, onKey) {
  const pointers = new Map();
  let pinch = null;
  const local = (e) => {
    const r = canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  };
  const spread = () => {
    const [a, b] = [...pointers.values()];
    return { d: Math.hypot(a[0] - b[0], a[1] - b[1]), c: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2] };
  };

  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    try { canvas.setPointerCapture(e.pointerId); } catch { /* synthetic or already released pointer */ }
    pointers.set(e.pointerId, local(e));
    if (pointers.size === 1) {
      const [x, y] = local(e);
      demo.pointerDown(x, y, e.button, e.shiftKey);
    } else if (pointers.size === 2) {
      demo.pointerUp();
      pinch = spread();
    }
    e.preventDefault();
  });
  canvas.addEventListener('pointermove', (e) => {
    const p = local(e);
    if (pointers.has(e.pointerId)) pointers.set(e.pointerId, p);
    if (pinch && pointers.size === 2) {
      const now = spread();
      if (now.d > 1 && pinch.d > 1) demo.zoom(pinch.d / now.d);
      demo.pan(now.c[0] - pinch.c[0], now.c[1] - pinch.c[1]);
      pinch = now;
      return;
    }
    canvas.style.cursor = demo.pointerMove(p[0], p[1]);
  });
  const release = (e) => {
    if (!pointers.has(e.pointerId)) return;
    pointers.delete(e.pointerId);
    if (pinch) {
      if (pointers.size === 0) pinch = null;
      return;
    }
    if (pointers.size === 0) demo.pointerUp();
  };
  canvas.addEventListener('pointerup', release);
  canvas.addEventListener('pointercancel', release);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const dy = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
    demo.zoom(Math.exp(dy * 0.0012));
  }, { passive: false });
  canvas.addEventListener('dblclick', () => demo.focus(true));

  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLTextAreaElement) return;
    if (e.key === ' ') { e.preventDefault(); onKey('play'); }
    if (e.key === 'ArrowLeft') onKey('back');
    if (e.key === 'ArrowRight') onKey('forward');
  });
}
