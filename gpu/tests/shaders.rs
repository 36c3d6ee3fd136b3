//! Every WGSL file under gpu/shaders parses and validates with naga, on the CPU, as the
//! crate builds it: `scene_vertex.wgsl` and `fullscreen.wgsl` prepended to the others.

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
        let source = if path
            .file_name()
            .is_some_and(|n| n == "scene_vertex.wgsl" || n == "fullscreen.wgsl")
        {
            body
        } else {
            format!("{prelude}\n{body}")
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
