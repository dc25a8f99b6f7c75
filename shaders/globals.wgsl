// The uniform block every graspik shader shares; the renderer prepends this file to each one
// (src/render/gpu.rs), and its layout is `Globals` there.

struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    // x: 1 when the target is not sRGB (encode here), y: floor fade radius (mm), zw: floor centre
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;
