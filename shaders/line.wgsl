// Unlit lines (the floor grid, fingertip-to-target errors).

// `Globals` and `g` come from globals.wgsl, prepended by the renderer.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) world: vec3<f32>,
};

@vertex
fn vs_main(@location(0) pos: vec3<f32>, @location(1) color: vec4<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = g.view_proj * vec4<f32>(pos, 1.0);
    out.color = color;
    out.world = pos;
    return out;
}

@fragment
fn fs_main(i: VertexOut) -> @location(0) vec4<f32> {
    let d = length(i.world.xy - g.params.zw);
    let fade = clamp((d - g.params.y * 0.6) / (g.params.y * 0.4), 0.0, 1.0);
    let bg = vec3<f32>(0.012, 0.014, 0.02);
    var c = mix(i.color.rgb, bg, fade);
    if (g.params.x > 0.5) {
        c = pow(max(c, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.2));
    }
    return vec4<f32>(c, 1.0);
}
