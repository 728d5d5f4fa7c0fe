// Unlit, one-pixel line segments (line list). Colours arrive in linear light.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    // Lift the line a little toward the eye (a fixed fraction of its distance), so edges drawn
    // on a surface (a collider box over its mesh) win the depth test instead of flickering.
    // Depth bias would do this for triangles only: WebGPU forbids it for line topologies.
    let lifted = mix(in.position, frame.eye.xyz, frame.output.y);
    var out: VertexOut;
    out.clip = frame.view_proj * vec4<f32>(lifted, 1.0);
    out.color = in.color;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return encode_output(in.color);
}
