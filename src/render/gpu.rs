//! The wgpu renderer: two pipelines (lit instanced primitives, unlit lines), one uniform
//! buffer, a depth buffer and optional MSAA. `new / resize / render`, as the wgpu examples.
//!
//! It draws into any colour view of the format it was made for: a canvas surface in the page,
//! an offscreen texture in the native test ([`render_to_rgba`]).

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

use super::mesh::{GpuInstance, GpuLineVertex, Mesh, Vertex};
use crate::demo::camera::OrbitCamera;
use crate::demo::draw::{DrawList, Shape, SHAPES};
use crate::demo::meshes::MeshLibrary;

/// The depth buffer's format (available on WebGPU, WebGL2 and Vulkan).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// The background colour (linear RGB).
pub const BACKGROUND: [f32; 3] = [0.012, 0.014, 0.02];

/// The shaders, each with the shared uniform block (`shaders/globals.wgsl`) in front.
const MESH_WGSL: &str = concat!(
    include_str!("../../shaders/globals.wgsl"),
    include_str!("../../shaders/mesh.wgsl")
);
const LINE_WGSL: &str = concat!(
    include_str!("../../shaders/globals.wgsl"),
    include_str!("../../shaders/line.wgsl")
);

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    params: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// A growable vertex buffer.
struct Stream {
    buffer: wgpu::Buffer,
    capacity: u64,
    label: &'static str,
}

impl Stream {
    fn new(device: &wgpu::Device, label: &'static str, capacity: u64) -> Stream {
        Stream {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: capacity,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            capacity,
            label,
        }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let need = bytes.len() as u64;
        if need > self.capacity {
            *self = Stream::new(device, self.label, need.next_power_of_two());
        }
        if need > 0 {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// The renderer: pipelines, meshes, buffers, depth and MSAA targets.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    format: wgpu::TextureFormat,
    sample_count: u32,
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<GpuMesh>,
    /// The uploaded meshes of a [`MeshLibrary`] (vertex buffer, vertex count), by index.
    user_meshes: Vec<(wgpu::Buffer, u32)>,
    instances: Stream,
    lines: Stream,
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
    size: (u32, u32),
    scratch: Vec<GpuInstance>,
    scratch_lines: Vec<GpuLineVertex>,
    /// Whether the target format applies the sRGB curve itself.
    srgb_target: bool,
    /// Floor height (mm) used by the fade.
    pub floor_z: f32,
    /// Floor fade radius (mm) and centre.
    pub floor_fade: (f32, [f32; 2]),
}

impl Renderer {
    /// A renderer drawing into `format` targets with `sample_count` samples (1 or 4), initially
    /// `width × height` pixels.
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        sample_count: u32,
        width: u32,
        height: u32,
    ) -> Renderer {
        let mesh_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(MESH_WGSL.into()),
        });
        let line_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("line.wgsl"),
            source: wgpu::ShaderSource::Wgsl(LINE_WGSL.into()),
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let depth_state = wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let target = [Some(wgpu::ColorTargetState {
            format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<GpuInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![
                    2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
                ],
            }),
        ];
        let mesh_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("mesh"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &mesh_shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &mesh_buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(depth_state.clone()),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &mesh_shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        });
        let line_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<GpuLineVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
        })];
        let line_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lines"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &line_shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &line_buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth_stencil: Some(depth_state),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &line_shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        });
        let shapes = [Shape::Cylinder, Shape::Sphere, Shape::Cube, Shape::Cone];
        let meshes = shapes
            .iter()
            .map(|&s| {
                let m = Mesh::unit(s);
                GpuMesh {
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("mesh vertices"),
                        contents: bytemuck::cast_slice(&m.vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("mesh indices"),
                        contents: bytemuck::cast_slice(&m.indices),
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    count: m.indices.len() as u32,
                }
            })
            .collect();
        let (depth, msaa) = targets(device, format, sample_count, width, height);
        Renderer {
            device: device.clone(),
            queue: queue.clone(),
            format,
            sample_count,
            mesh_pipeline,
            line_pipeline,
            globals,
            bind_group,
            meshes,
            user_meshes: Vec::new(),
            instances: Stream::new(device, "instances", 64 * 1024),
            lines: Stream::new(device, "lines", 64 * 1024),
            depth,
            msaa,
            size: (width.max(1), height.max(1)),
            scratch: Vec::new(),
            scratch_lines: Vec::new(),
            srgb_target: format.is_srgb(),
            floor_z: 0.0,
            floor_fade: (3000.0, [0.0, 0.0]),
        }
    }

    /// The colour format drawn into.
    #[must_use]
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Samples per pixel.
    #[must_use]
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Current target size (pixels).
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Resizes the depth and MSAA targets (no-op when unchanged).
    pub fn resize(&mut self, width: u32, height: u32) {
        let (w, h) = (width.max(1), height.max(1));
        if (w, h) == self.size {
            return;
        }
        let (depth, msaa) = targets(&self.device, self.format, self.sample_count, w, h);
        self.depth = depth;
        self.msaa = msaa;
        self.size = (w, h);
    }

    /// The background colour as the target stores it.
    #[must_use]
    pub fn clear_color(&self) -> wgpu::Color {
        let enc = |c: f32| {
            if self.srgb_target {
                f64::from(c)
            } else {
                f64::from(c.powf(1.0 / 2.2))
            }
        };
        wgpu::Color {
            r: enc(BACKGROUND[0]),
            g: enc(BACKGROUND[1]),
            b: enc(BACKGROUND[2]),
            a: 1.0,
        }
    }

    /// Uploads the meshes of `library` not uploaded yet (indices never change, so this is the
    /// tail of its list).
    pub fn sync_meshes(&mut self, library: &MeshLibrary) {
        for m in &library.meshes()[self.user_meshes.len().min(library.meshes().len())..] {
            let vertices: Vec<Vertex> = m
                .positions
                .iter()
                .zip(&m.normals)
                .map(|(&pos, &normal)| Vertex { pos, normal })
                .collect();
            let buffer = self
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("user mesh"),
                    contents: bytemuck::cast_slice(&vertices),
                    usage: wgpu::BufferUsages::VERTEX,
                });
            self.user_meshes.push((buffer, vertices.len() as u32));
        }
    }

    /// Draws `list` seen by `camera` into `target` (a view of this renderer's format and size).
    /// Instances of meshes not uploaded by [`Renderer::sync_meshes`] are skipped.
    pub fn render(&mut self, target: &wgpu::TextureView, list: &DrawList, camera: &OrbitCamera) {
        let vp: Mat4 = camera.view_projection();
        let eye = camera.eye();
        let light = Vec3::new(0.45, 0.25, 0.86).normalize();
        let g = Globals {
            view_proj: vp.to_cols_array_2d(),
            eye: [eye.x, eye.y, eye.z, 1.0],
            light: [light.x, light.y, light.z, self.floor_z],
            params: [
                if self.srgb_target { 0.0 } else { 1.0 },
                self.floor_fade.0,
                self.floor_fade.1[0],
                self.floor_fade.1[1],
            ],
        };
        self.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));

        self.scratch.clear();
        let mut ranges = [(0u32, 0u32); SHAPES];
        for (s, v) in list.instances.iter().enumerate() {
            let start = self.scratch.len() as u32;
            self.scratch.extend(v.iter().map(GpuInstance::from));
            ranges[s] = (start, self.scratch.len() as u32);
        }
        // Mesh instances grouped by mesh, one draw each.
        let mut order: Vec<usize> = (0..list.meshes.len())
            .filter(|&i| list.meshes[i].0 < self.user_meshes.len())
            .collect();
        order.sort_by_key(|&i| list.meshes[i].0);
        let mut mesh_ranges: Vec<(usize, u32, u32)> = Vec::new();
        for &i in &order {
            let (m, inst) = &list.meshes[i];
            let at = self.scratch.len() as u32;
            self.scratch.push(GpuInstance::from(inst));
            match mesh_ranges.last_mut() {
                Some(r) if r.0 == *m => r.2 = at + 1,
                _ => mesh_ranges.push((*m, at, at + 1)),
            }
        }
        self.instances.write(
            &self.device,
            &self.queue,
            bytemuck::cast_slice(&self.scratch),
        );
        self.scratch_lines.clear();
        self.scratch_lines
            .extend(list.lines.iter().map(GpuLineVertex::from));
        self.lines.write(
            &self.device,
            &self.queue,
            bytemuck::cast_slice(&self.scratch_lines),
        );

        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        {
            let (view, resolve) = match &self.msaa {
                Some(m) => (m, Some(target)),
                None => (target, None),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(self.clear_color()),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.bind_group, &[]);
            if !list.lines.is_empty() {
                pass.set_pipeline(&self.line_pipeline);
                pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
                pass.draw(0..list.lines.len() as u32, 0..1);
            }
            if !self.scratch.is_empty() {
                pass.set_pipeline(&self.mesh_pipeline);
                pass.set_vertex_buffer(1, self.instances.buffer.slice(..));
                for (s, mesh) in self.meshes.iter().enumerate() {
                    let (a, b) = ranges[s];
                    if a == b {
                        continue;
                    }
                    pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..mesh.count, 0, a..b);
                }
                for &(m, a, b) in &mesh_ranges {
                    let (buffer, count) = &self.user_meshes[m];
                    pass.set_vertex_buffer(0, buffer.slice(..));
                    pass.draw(0..*count, a..b);
                }
            }
        }
        self.queue.submit(Some(encoder.finish()));
    }
}

fn targets(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    samples: u32,
    width: u32,
    height: u32,
) -> (wgpu::TextureView, Option<wgpu::TextureView>) {
    let size = wgpu::Extent3d {
        width: width.max(1),
        height: height.max(1),
        depth_or_array_layers: 1,
    };
    let depth = device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size,
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default());
    let msaa = (samples > 1).then(|| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("msaa"),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&wgpu::TextureViewDescriptor::default())
    });
    (depth, msaa)
}

/// The sample count to use for `format` on `adapter`: 4 when supported, else 1.
#[must_use]
pub fn pick_sample_count(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    let flags = adapter.get_texture_format_features(format).flags;
    let depth = adapter.get_texture_format_features(DEPTH_FORMAT).flags;
    if flags.sample_count_supported(4) && depth.sample_count_supported(4) {
        4
    } else {
        1
    }
}

/// Renders one frame offscreen and reads it back as tightly packed RGBA8 (sRGB) rows, top row
/// first. Native only (it blocks on the GPU).
#[cfg(not(target_arch = "wasm32"))]
pub fn render_to_rgba(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    renderer: &mut Renderer,
    list: &DrawList,
    camera: &OrbitCamera,
) -> Result<Vec<u8>, String> {
    let (w, h) = renderer.size();
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("offscreen"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: renderer.format(),
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    renderer.render(&view, list, camera);
    let row = (w * 4).div_ceil(256) * 256;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(row * h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: &texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    queue.submit(Some(encoder.finish()));
    let slice = buffer.slice(..);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| format!("render_to_rgba: waiting for the GPU failed: {e}"))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| format!("render_to_rgba: mapping the readback buffer failed: {e:?}"))?;
    let mut out = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        let start = (y * row) as usize;
        out.extend_from_slice(&data[start..start + (w * 4) as usize]);
    }
    drop(data);
    buffer.unmap();
    Ok(out)
}
