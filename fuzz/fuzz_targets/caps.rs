#![no_main]
libfuzzer_sys::fuzz_target!(|input: gnomon_fuzz::LoopInput| gnomon_fuzz::caps(&input));
