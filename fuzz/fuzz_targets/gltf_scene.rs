#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = gnomon_fuzz::gltf_scene(data);
});
