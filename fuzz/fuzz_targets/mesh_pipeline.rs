#![no_main]
libfuzzer_sys::fuzz_target!(|input: gnomon_fuzz::MeshInput| {
    let _ = gnomon_fuzz::mesh_pipeline(&input);
});
