#![no_main]
libfuzzer_sys::fuzz_target!(|input: gnomon_fuzz::MathInput| gnomon_fuzz::shadowmath(&input));
