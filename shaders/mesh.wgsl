// Lit, instanced primitives (cylinders, spheres, cubes, cones) of the graspik renderer.
// Instance colour alpha above 1 adds (alpha - 1) of self-illumination (highlighted joints).

// `Globals` and `g` come from globals.wgsl, prepended by the renderer.

struct VertexIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let m = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let world = m * vec4<f32>(v.pos, 1.0);
    // M = R S: the inverse transpose is R S^-1 = M S^-2, S^2 being the columns' squared lengths.
    let s2 = vec3<f32>(dot(v.m0.xyz, v.m0.xyz), dot(v.m1.xyz, v.m1.xyz), dot(v.m2.xyz, v.m2.xyz));
    let n = (m * vec4<f32>(v.normal / max(s2, vec3<f32>(1e-12)), 0.0)).xyz;
    var out: VertexOut;
    out.clip = g.view_proj * world;
    out.world = world.xyz;
    out.normal = n;
    out.color = v.color;
    return out;
}

fn encode(c: vec3<f32>) -> vec3<f32> {
    if (g.params.x > 0.5) {
        return pow(max(c, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.2));
    }
    return c;
}

@fragment
fn fs_main(i: VertexOut) -> @location(0) vec4<f32> {
    var n = normalize(i.normal);
    let v = normalize(g.eye.xyz - i.world);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let l = normalize(g.light.xyz);
    let sky = vec3<f32>(0.34, 0.38, 0.46);
    let ground = vec3<f32>(0.10, 0.09, 0.08);
    let ambient = mix(ground, sky, n.z * 0.5 + 0.5);
    let diffuse = max(dot(n, l), 0.0) * vec3<f32>(1.0, 0.96, 0.9);
    let fill = max(dot(n, normalize(vec3<f32>(-0.6, 0.5, 0.3))), 0.0) * vec3<f32>(0.18, 0.2, 0.26);
    let h = normalize(l + v);
    let spec = pow(max(dot(n, h), 0.0), 56.0) * 0.28;
    let rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.12;
    let glow = max(i.color.a - 1.0, 0.0);
    var c = i.color.rgb * (ambient + diffuse + fill) + vec3<f32>(spec + rim);
    c = mix(c, i.color.rgb * 1.15, glow);
    // Fade the far floor into the background.
    let d = length(i.world.xy - g.params.zw);
    let fade = clamp((d - g.params.y * 0.6) / (g.params.y * 0.4), 0.0, 1.0);
    let bg = vec3<f32>(0.012, 0.014, 0.02);
    if (i.world.z < g.light.w + 0.5) {
        c = mix(c, bg, fade);
    }
    return vec4<f32>(encode(c), 1.0);
}
