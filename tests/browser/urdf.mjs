// Independent geometry of URDF robots for the browser test: the joints and the links' mesh
// visuals read from the URDF text with a few regular expressions, forward kinematics in float64
// (origin, then a rotation about the joint's axis), and the centroid of each binary STL mesh:
// where the page must have drawn each mesh, computed without the page's code.

import { readFileSync } from 'node:fs';
import { join } from 'node:path';

const attr = (tag, name) => {
  const m = tag.match(new RegExp(`\\b${name}\\s*=\\s*"([^"]*)"`));
  return m ? m[1] : null;
};
const nums = (s, dflt) => (s == null ? dflt : s.trim().split(/\s+/).map(Number));

/** 4×4 row-major products. */
function mul(x, y) {
  return x.map((row) => [0, 1, 2, 3].map((j) => row.reduce((s, v, k) => s + v * y[k][j], 0)));
}
/** URDF's origin: translation (metres → mm), then Rz(yaw)·Ry(pitch)·Rx(roll). Points it maps are in mm. */
export function origin([x, y, z], [r, p, w]) {
  const [cr, sr, cp, sp, cw, sw] = [Math.cos(r), Math.sin(r), Math.cos(p), Math.sin(p), Math.cos(w), Math.sin(w)];
  return [
    [cw * cp, cw * sp * sr - sw * cr, cw * sp * cr + sw * sr, x * 1000],
    [sw * cp, sw * sp * sr + cw * cr, sw * sp * cr - cw * sr, y * 1000],
    [-sp, cp * sr, cp * cr, z * 1000],
    [0, 0, 0, 1],
  ];
}
/** Rotation by `t` radians about the unit vector `a` (Rodrigues). */
function rotation(a, t) {
  const n = Math.hypot(...a);
  const [x, y, z] = a.map((v) => v / n);
  const [c, s, k] = [Math.cos(t), Math.sin(t), 1 - Math.cos(t)];
  return [
    [c + x * x * k, x * y * k - z * s, x * z * k + y * s, 0],
    [y * x * k + z * s, c + y * y * k, y * z * k - x * s, 0],
    [z * x * k - y * s, z * y * k + x * s, c + z * z * k, 0],
    [0, 0, 0, 1],
  ];
}

/** The joints and mesh visuals of a URDF file's text. */
export function readUrdf(text) {
  text = text.replace(/<!--[\s\S]*?-->/g, '');
  const joints = [...text.matchAll(/<joint\b([^>]*)>([\s\S]*?)<\/joint>/g)].map(([, head, body]) => {
    const o = body.match(/<origin\b[^>]*>/);
    const ax = body.match(/<axis\b[^>]*>/);
    return {
      name: attr(head, 'name'),
      type: attr(head, 'type'),
      parent: attr(body.match(/<parent\b[^>]*>/)[0], 'link'),
      child: attr(body.match(/<child\b[^>]*>/)[0], 'link'),
      xyz: nums(o && attr(o[0], 'xyz'), [0, 0, 0]),
      rpy: nums(o && attr(o[0], 'rpy'), [0, 0, 0]),
      axis: nums(ax && attr(ax[0], 'xyz'), [1, 0, 0]),
    };
  });
  const meshes = [];
  for (const [, head, body] of text.matchAll(/<link\b([^>]*)>([\s\S]*?)<\/link>/g)) {
    for (const [, visual] of body.matchAll(/<visual\b[^>]*>([\s\S]*?)<\/visual>/g)) {
      const mesh = visual.match(/<mesh\b[^>]*>/);
      if (!mesh) continue;
      const o = visual.match(/<origin\b[^>]*>/);
      meshes.push({
        link: attr(head, 'name'),
        file: attr(mesh[0], 'filename'),
        xyz: nums(o && attr(o[0], 'xyz'), [0, 0, 0]),
        rpy: nums(o && attr(o[0], 'rpy'), [0, 0, 0]),
      });
    }
  }
  return { joints, meshes };
}

/**
 * World transforms (mm) of every link of `robot` (from readUrdf), its root at `base`, the
 * moving joints at `values` (radians or metres, by joint name; absent: 0).
 */
export function linkPoses(robot, values, base) {
  const byChild = new Map(robot.joints.map((j) => [j.child, j]));
  const poses = new Map();
  const pose = (link) => {
    if (poses.has(link)) return poses.get(link);
    const j = byChild.get(link);
    let t;
    if (!j) t = base;
    else {
      t = mul(pose(j.parent), origin(j.xyz, j.rpy));
      const q = values.get(j.name) || 0;
      if (j.type === 'revolute' || j.type === 'continuous') t = mul(t, rotation(j.axis, q));
      else if (j.type === 'prismatic') {
        const n = Math.hypot(...j.axis);
        t = mul(t, [[1, 0, 0, (j.axis[0] / n) * q * 1000], [0, 1, 0, (j.axis[1] / n) * q * 1000], [0, 0, 1, (j.axis[2] / n) * q * 1000], [0, 0, 0, 1]]);
      }
    }
    poses.set(link, t);
    return t;
  };
  for (const j of robot.joints) { pose(j.child); pose(j.parent); }
  return poses;
}

/** The centroid (file units) of a binary STL's vertices. */
export function stlCentroid(bytes) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const n = dv.getUint32(80, true);
  const c = [0, 0, 0];
  for (let t = 0; t < n; t++) for (let v = 0; v < 3; v++) for (let k = 0; k < 3; k++) {
    c[k] += dv.getFloat32(84 + 50 * t + 12 + 12 * v + 4 * k, true);
  }
  return c.map((s) => s / (3 * n));
}

/** Applies transform `t` to point `p`. */
export function apply(t, p) {
  return [0, 1, 2].map((i) => t[i][0] * p[0] + t[i][1] * p[1] + t[i][2] * p[2] + t[i][3]);
}

/**
 * Where each mesh of the hand should appear (world mm): its centroid through the visual's
 * origin and its link's pose. `meshDir` holds the files by name.
 */
export function meshCentroids(robot, poses, meshDir) {
  return robot.meshes.map((m) => {
    const file = m.file.split('/').pop();
    const c = stlCentroid(readFileSync(join(meshDir, file))).map((v) => v * 1000);
    const local = apply(origin(m.xyz, m.rpy), c);
    return { link: m.link, file, world: apply(poses.get(m.link), local) };
  });
}

export { mul };
