//! Every WGSL file under gpu/shaders parses and validates with naga, on the CPU, as the
//! crate builds it: `scene_vertex.wgsl` and `fullscreen.wgsl` prepended to the others, the
//! shading model to the forward and deferred passes, and the AO prelude to the screen-space
//! AO passes, and the shadow lookup library to the visibility pass and SDSM's bounds
//! reduction.

#[test]
fn every_shader_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let prelude = format!(
        "{}\n{}",
        gnomon_gpu::SCENE_VERTEX_WGSL,
        gnomon_gpu::FULLSCREEN_WGSL
    );
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("gpu/shaders exists") {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "wgsl") {
            continue;
        }
        let body = std::fs::read_to_string(&path).unwrap();
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        // The preludes each file is built with (see gpu/src/passes).
        let source = match name.as_str() {
            "scene_vertex.wgsl" | "fullscreen.wgsl" | "vertex_ao.wgsl" | "texture_ao.wgsl"
            | "ao_common.wgsl" | "shadow_lookup.wgsl" | "stencil_frame.wgsl" => body,
            // The shared frame before the stencil passes.
            "stencil_volume.wgsl" | "stencil_host_prepass.wgsl" => {
                format!("{prelude}\n{}\n{body}", read("stencil_frame.wgsl"))
            }
            // The lookup library (gnomon_gpu::wgsl) before the visibility pass.
            "visibility.wgsl" => format!("{prelude}\n{}\n{body}", gnomon_gpu::wgsl::SHADOW_LOOKUP),
            // And alone before SDSM's bounds reduction (its cascade selection).
            "sdsm_bounds.wgsl" => format!("{}\n{body}", gnomon_gpu::wgsl::SHADOW_LOOKUP),
            // The compute passes that stand alone.
            "depth_reduce.wgsl" | "silhouette_classify.wgsl" | "silhouette_edges.wgsl" => body,
            // `shade` reads the uniform its users declare.
            "lighting.wgsl" => {
                format!("{body}\n@group(0) @binding(0) var<uniform> shading: Shading;")
            }
            "shading.wgsl" | "deferred.wgsl" => {
                format!("{prelude}\n{}\n{body}", read("lighting.wgsl"))
            }
            "ssao.wgsl" | "gtao.wgsl" | "ssdo.wgsl" | "ao_blur.wgsl" => format!(
                "{}\n{}\n{body}",
                gnomon_gpu::FULLSCREEN_WGSL,
                read("ao_common.wgsl")
            ),
            _ => format!("{prelude}\n{body}"),
        };
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        count += 1;
    }
    assert!(
        count >= 6,
        "found only {count} shaders in {}",
        dir.display()
    );
}

/// The value of `const NAME: u32 = Nu;` in `source`.
fn wgsl_u32(source: &str, name: &str) -> u32 {
    let line = source
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("const {name}: u32 = ")))
        .unwrap_or_else(|| panic!("no const {name} in the shader"));
    let value = line.split('=').nth(1).unwrap().trim();
    value[..value.find('u').unwrap()].parse().unwrap()
}

/// The visibility pipeline's typed key and the shader's constants name the same variants:
/// the WGSL side is written by hand, so a variant added or renumbered on one side only
/// fails here.
#[test]
fn the_visibility_key_matches_the_shader_constants() {
    use gnomon_gpu::{BiasMode, FilterMode, LightKind, VisibilityOutput};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let shader = std::fs::read_to_string(dir.join("visibility.wgsl")).unwrap();
    let lookup = gnomon_gpu::wgsl::SHADOW_LOOKUP;
    let pairs: [(&str, &str, u32); 22] = [
        (&shader, "LIGHT_DIRECTIONAL", LightKind::Directional as u32),
        (&shader, "LIGHT_SPOT", LightKind::Spot as u32),
        (&shader, "LIGHT_POINT", LightKind::Point as u32),
        (&shader, "BIAS_PLAIN", BiasMode::Plain as u32),
        (&shader, "BIAS_SLOPE", BiasMode::Slope as u32),
        (&shader, "BIAS_RELATIVE", BiasMode::Relative as u32),
        (
            &shader,
            "BIAS_RECEIVER_PLANE",
            BiasMode::ReceiverPlane as u32,
        ),
        (lookup, "GNOMON_BIAS_PLAIN", BiasMode::Plain as u32),
        (lookup, "GNOMON_BIAS_SLOPE", BiasMode::Slope as u32),
        (lookup, "GNOMON_BIAS_RELATIVE", BiasMode::Relative as u32),
        (
            lookup,
            "GNOMON_BIAS_RECEIVER_PLANE",
            BiasMode::ReceiverPlane as u32,
        ),
        (&shader, "FILTER_NEAREST", FilterMode::Nearest as u32),
        (&shader, "FILTER_HARDWARE", FilterMode::Hardware as u32),
        (&shader, "FILTER_BOX", FilterMode::Box as u32),
        (&shader, "FILTER_DISK", FilterMode::Disk as u32),
        (&shader, "FILTER_PCSS", FilterMode::Pcss as u32),
        (&shader, "FILTER_TENT", FilterMode::Tent as u32),
        (&shader, "FILTER_CONTACT", FilterMode::Contact as u32),
        (
            &shader,
            "FILTER_BACKPROJECTION",
            FilterMode::Backprojection as u32,
        ),
        (
            &shader,
            "OUT_VISIBILITY",
            VisibilityOutput::Visibility as u32,
        ),
        (
            &shader,
            "OUT_CASCADE",
            VisibilityOutput::CascadeIndex as u32,
        ),
        (
            &shader,
            "OUT_TEXELS_PER_PIXEL",
            VisibilityOutput::TexelsPerPixel as u32,
        ),
    ];
    for (source, name, rust) in pairs {
        assert_eq!(wgsl_u32(source, name), rust, "{name}");
    }
    // The key's constants are the shader's override names.
    for (name, _) in gnomon_gpu::VisibilityKey::default().constants() {
        assert!(
            shader.contains(&format!("override {name}: u32")),
            "no override {name}"
        );
    }
}
