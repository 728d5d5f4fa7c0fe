// Lit triangle meshes, instanced: Lambert diffuse + ambient + a Blinn-Phong highlight from one
// directional light. Colours arrive in linear light.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct InstanceIn {
    // Local -> world, by columns.
    @location(2) model_0: vec4<f32>,
    @location(3) model_1: vec4<f32>,
    @location(4) model_2: vec4<f32>,
    @location(5) model_3: vec4<f32>,
    // Inverse transpose of the model's 3x3 part, by columns (w unused).
    @location(6) normal_0: vec4<f32>,
    @location(7) normal_1: vec4<f32>,
    @location(8) normal_2: vec4<f32>,
    @location(9) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) world_normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

fn transform(vertex: VertexIn, instance: InstanceIn) -> VertexOut {
    let model = mat4x4<f32>(instance.model_0, instance.model_1, instance.model_2, instance.model_3);
    let normal_matrix = mat3x3<f32>(instance.normal_0.xyz, instance.normal_1.xyz, instance.normal_2.xyz);
    let world = model * vec4<f32>(vertex.position, 1.0);
    var out: VertexOut;
    out.clip = frame.view_proj * world;
    out.world_position = world.xyz;
    out.world_normal = normal_matrix * vertex.normal;
    out.color = instance.color;
    return out;
}

@vertex
fn vs_main(vertex: VertexIn, instance: InstanceIn) -> VertexOut {
    return transform(vertex, instance);
}

// Overlays (drawn on top of the scene): depth squeezed into [0, OVERLAY_DEPTH], in front of
// any other geometry farther than about 1.001 x the near plane, and still ordered among
// themselves. Scaling clip z (not z / w) keeps the depth interpolation perspective-correct.
const OVERLAY_DEPTH: f32 = 0.0009765625; // 1 / 1024

@vertex
fn vs_overlay(vertex: VertexIn, instance: InstanceIn) -> VertexOut {
    var out = transform(vertex, instance);
    out.clip.z = out.clip.z * OVERLAY_DEPTH;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let n = normalize(in.world_normal);
    let l = frame.light_dir.xyz;
    let v = normalize(frame.eye.xyz - in.world_position);
    let h = normalize(l + v);
    let diffuse = max(dot(n, l), 0.0);
    // A soft fill from the opposite side, so faces turned away from the light keep their shape.
    let fill = 0.25 * max(dot(n, -l), 0.0);
    let specular = select(0.0, pow(max(dot(n, h), 0.0), frame.lighting.w), diffuse > 0.0);
    let shade = frame.lighting.x + frame.lighting.y * (diffuse + fill);
    let rgb = in.color.rgb * shade + vec3<f32>(frame.lighting.z * specular);
    return encode_output(vec4<f32>(rgb, in.color.a));
}
