//! The WGSL sources, assembled at compile time from the `.wgsl` files beside this module.
//!
//! `common.wgsl` (the per-frame uniform block and the output encoding) is prepended to each
//! pipeline's own file, so every constant here is a complete, self-contained module.

/// Lit, instanced triangle meshes (`vs_main`, `fs_main`).
pub const MESH: &str = concat!(
    include_str!("shaders/common.wgsl"),
    "\n",
    include_str!("shaders/mesh.wgsl")
);

/// Unlit line segments (`vs_main`, `fs_main`).
pub const LINES: &str = concat!(
    include_str!("shaders/common.wgsl"),
    "\n",
    include_str!("shaders/lines.wgsl")
);

/// Every shader module, with a name for messages.
pub const ALL: [(&str, &str); 2] = [("mesh", MESH), ("lines", LINES)];

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use wgpu::naga;

    use super::ALL;

    fn parse_and_validate(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
        let module = naga::front::wgsl::parse_str(source)
            .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(source)));
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(source)));
        (module, info)
    }

    /// Parse and validate with no optional capabilities (what WebGPU and WebGL2 guarantee).
    #[test]
    fn shaders_validate() {
        for (name, source) in ALL {
            let (module, _) = parse_and_validate(name, source);
            for entry in ["vs_main", "fs_main"] {
                assert!(
                    module.entry_points.iter().any(|e| e.name == entry),
                    "{name}.wgsl lacks {entry}"
                );
            }
        }
    }

    /// Translate to GLSL ES 3.00, the language WebGL2 runs, as wgpu's GL backend does.
    #[test]
    fn shaders_translate_to_glsl_es_300() {
        use naga::back::glsl;
        for (name, source) in ALL {
            let (module, info) = parse_and_validate(name, source);
            for entry in &module.entry_points {
                let options = glsl::Options {
                    version: glsl::Version::Embedded {
                        version: 300,
                        is_webgl: true,
                    },
                    ..glsl::Options::default()
                };
                let pipeline_options = glsl::PipelineOptions {
                    shader_stage: entry.stage,
                    entry_point: entry.name.clone(),
                    multiview: None,
                };
                let mut out = String::new();
                let mut writer = glsl::Writer::new(
                    &mut out,
                    &module,
                    &info,
                    &options,
                    &pipeline_options,
                    naga::proc::BoundsCheckPolicies::default(),
                )
                .unwrap_or_else(|e| panic!("{name}.wgsl {}: {e}", entry.name));
                writer
                    .write()
                    .unwrap_or_else(|e| panic!("{name}.wgsl {}: {e}", entry.name));
                assert!(out.starts_with("#version 300 es"), "{out}");
            }
        }
    }
}
