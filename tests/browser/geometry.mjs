// Independent geometry for the browser test: forward kinematics of a model file's arm (plain
// DH products, eq. 1, in float64) and a pinhole projection from the camera's pose, written
// here without the page's code, so that pixel checks do not trust the page's own projection.

const rad = (d) => (d * Math.PI) / 180;

// 4×4 row-major products of eq. (1): Rz(θ)·Tz(d)·Tx(a)·Rx(α).
function dh(thetaDeg, alphaDeg, a, d) {
  const [ct, st, ca, sa] = [Math.cos(rad(thetaDeg)), Math.sin(rad(thetaDeg)), Math.cos(rad(alphaDeg)), Math.sin(rad(alphaDeg))];
  return [
    [ct, -st * ca, st * sa, a * ct],
    [st, ct * ca, -ct * sa, a * st],
    [0, sa, ca, d],
    [0, 0, 0, 1],
  ];
}
function mul(x, y) {
  return x.map((row) => [0, 1, 2, 3].map((j) => row.reduce((s, v, k) => s + v * y[k][j], 0)));
}

/**
 * The drawn points of the arm of `spec` (a model file: mm, degrees) at `jointsDeg`: every arm
 * frame's origin and the midpoints of the two segments of each DH link (d along the previous z
 * axis, then a to the next origin) that are longer than `minMm`.
 */
export function armPoints(spec, jointsDeg, minMm = 50) {
  let t = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
  const pts = [];
  spec.arm.forEach((j, i) => {
    const o = [t[0][3], t[1][3], t[2][3]];
    const z = [t[0][2], t[1][2], t[2][2]];
    t = mul(t, dh(jointsDeg[i] + (j.theta || 0), j.alpha, j.a, j.d));
    const o2 = [t[0][3], t[1][3], t[2][3]];
    const along = (o2[0] - o[0]) * z[0] + (o2[1] - o[1]) * z[1] + (o2[2] - o[2]) * z[2];
    const corner = o.map((v, k) => v + along * z[k]);
    for (const [a, b] of [[o, corner], [corner, o2]]) {
      if (Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) > minMm) pts.push(a.map((v, k) => 0.5 * (v + b[k])));
    }
    pts.push(o2);
  });
  return pts;
}

/**
 * Where a camera orbiting `target` at `distance` mm, azimuth `yawDeg`, elevation `pitchDeg`,
 * vertical field of view `fovYDeg`, z up, puts world point `p` on a `viewport` (CSS px, y down).
 */
export function project({ target, distance, yawDeg, pitchDeg, fovYDeg }, viewport, p) {
  const [cy, sy, cp, sp] = [Math.cos(rad(yawDeg)), Math.sin(rad(yawDeg)), Math.cos(rad(pitchDeg)), Math.sin(rad(pitchDeg))];
  const eye = [target[0] + distance * cp * cy, target[1] + distance * cp * sy, target[2] + distance * sp];
  const sub = (a, b) => a.map((v, i) => v - b[i]);
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const unit = (a) => { const n = Math.hypot(...a); return a.map((v) => v / n); };
  const f = unit(sub(target, eye));
  const r = unit(cross(f, [0, 0, 1]));
  const u = cross(r, f);
  const rel = sub(p, eye);
  const depth = dot(rel, f);
  if (depth <= 0) return null;
  const focal = (0.5 * viewport[1]) / Math.tan(rad(fovYDeg) / 2);
  return [0.5 * viewport[0] + (focal * dot(rel, r)) / depth, 0.5 * viewport[1] - (focal * dot(rel, u)) / depth];
}
