//! The unit primitives the renderer instances (cylinder, sphere, cube, cone), as GPU vertex
//! data. What to draw, and where, is the GPU-free [`crate::demo::draw`]'s.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::demo::draw::{Instance, LineVertex, Shape};

/// A mesh vertex: position and normal in the primitive's unit frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Position.
    pub pos: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
}

/// [`Instance`] as the instance buffer holds it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuInstance {
    cols: [[f32; 4]; 4],
    color: [f32; 4],
}

impl From<&Instance> for GpuInstance {
    fn from(i: &Instance) -> Self {
        GpuInstance {
            cols: i.cols,
            color: i.color,
        }
    }
}

/// [`LineVertex`] as the line buffer holds it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuLineVertex {
    pos: [f32; 3],
    color: [f32; 4],
}

impl From<&LineVertex> for GpuLineVertex {
    fn from(v: &LineVertex) -> Self {
        GpuLineVertex {
            pos: v.pos,
            color: v.color,
        }
    }
}

/// An indexed triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle list indices, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// The unit mesh of `shape`.
    #[must_use]
    pub fn unit(shape: Shape) -> Mesh {
        match shape {
            Shape::Cylinder => unit_cylinder(24),
            Shape::Sphere => unit_sphere(16, 28),
            Shape::Cube => unit_cube(),
            Shape::Cone => unit_cone(20),
        }
    }

    fn push(&mut self, pos: Vec3, normal: Vec3) -> u32 {
        self.vertices.push(Vertex {
            pos: pos.to_array(),
            normal: normal.to_array(),
        });
        (self.vertices.len() - 1) as u32
    }
}

fn unit_cylinder(seg: u32) -> Mesh {
    let mut m = Mesh::default();
    for i in 0..=seg {
        let t = i as f32 / seg as f32 * std::f32::consts::TAU;
        let n = Vec3::new(t.cos(), t.sin(), 0.0);
        m.push(n + Vec3::Z * -0.5, n);
        m.push(n + Vec3::Z * 0.5, n);
    }
    for i in 0..seg {
        let a = 2 * i;
        m.indices
            .extend_from_slice(&[a, a + 2, a + 1, a + 1, a + 2, a + 3]);
    }
    for (z, nz) in [(-0.5f32, -1.0f32), (0.5, 1.0)] {
        let c = m.push(Vec3::new(0.0, 0.0, z), Vec3::Z * nz);
        let first = m.vertices.len() as u32;
        for i in 0..seg {
            let t = i as f32 / seg as f32 * std::f32::consts::TAU;
            m.push(Vec3::new(t.cos(), t.sin(), z), Vec3::Z * nz);
        }
        for i in 0..seg {
            let (a, b) = (first + i, first + (i + 1) % seg);
            if nz > 0.0 {
                m.indices.extend_from_slice(&[c, a, b]);
            } else {
                m.indices.extend_from_slice(&[c, b, a]);
            }
        }
    }
    m
}

fn unit_sphere(rings: u32, seg: u32) -> Mesh {
    let mut m = Mesh::default();
    for r in 0..=rings {
        let phi = r as f32 / rings as f32 * std::f32::consts::PI;
        for s in 0..=seg {
            let t = s as f32 / seg as f32 * std::f32::consts::TAU;
            let n = Vec3::new(phi.sin() * t.cos(), phi.sin() * t.sin(), phi.cos());
            m.push(n, n);
        }
    }
    let w = seg + 1;
    for r in 0..rings {
        for s in 0..seg {
            let a = r * w + s;
            let b = a + w;
            m.indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    m
}

fn unit_cube() -> Mesh {
    let mut m = Mesh::default();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let mut u = Vec3::ZERO;
            u[(axis + 1) % 3] = 1.0;
            let v = n.cross(u);
            let base = m.vertices.len() as u32;
            for (du, dv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                m.push(n + u * du + v * dv, n);
            }
            m.indices
                .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    m
}

fn unit_cone(seg: u32) -> Mesh {
    let mut m = Mesh::default();
    let k = std::f32::consts::FRAC_1_SQRT_2;
    for i in 0..seg {
        let t0 = i as f32 / seg as f32 * std::f32::consts::TAU;
        let t1 = (i + 1) as f32 / seg as f32 * std::f32::consts::TAU;
        let tm = 0.5 * (t0 + t1);
        let p0 = Vec3::new(t0.cos(), t0.sin(), 0.0);
        let p1 = Vec3::new(t1.cos(), t1.sin(), 0.0);
        let a = m.push(p0, Vec3::new(t0.cos() * k, t0.sin() * k, k));
        let b = m.push(p1, Vec3::new(t1.cos() * k, t1.sin() * k, k));
        let c = m.push(Vec3::Z, Vec3::new(tm.cos() * k, tm.sin() * k, k));
        m.indices.extend_from_slice(&[a, b, c]);
        let c0 = m.push(Vec3::ZERO, -Vec3::Z);
        let a0 = m.push(p0, -Vec3::Z);
        let b0 = m.push(p1, -Vec3::Z);
        m.indices.extend_from_slice(&[c0, b0, a0]);
    }
    m
}
