// Shared by mesh.wgsl and lines.wgsl (prepended to each by the renderer, see shaders.rs).

struct Frame {
    view_proj: mat4x4<f32>,
    // xyz: eye position (world).
    eye: vec4<f32>,
    // xyz: unit direction from the scene towards the light.
    light_dir: vec4<f32>,
    // x: ambient, y: diffuse, z: specular strength, w: specular exponent.
    lighting: vec4<f32>,
    // x: 1 when the target is not sRGB and the shader must encode, y: line lift toward the eye
    // (fraction of the distance), zw: unused.
    output: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

// Linear light -> sRGB encoding, for targets that do not encode in hardware.
fn encode_output(linear: vec4<f32>) -> vec4<f32> {
    if frame.output.x < 0.5 {
        return linear;
    }
    let c = clamp(linear.rgb, vec3<f32>(0.0), vec3<f32>(1.0));
    let low = c * 12.92;
    let high = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return vec4<f32>(select(high, low, c <= vec3<f32>(0.0031308)), linear.a);
}
