#![no_main]
libfuzzer_sys::fuzz_target!(|input: gnomon_fuzz::LoopInput| {
    let _ = gnomon_fuzz::caps(&input);
});
