#![no_main]
libfuzzer_sys::fuzz_target!(|input: gnomon_fuzz::MathInput| {
    let _ = gnomon_fuzz::shadowmath(&input);
});
