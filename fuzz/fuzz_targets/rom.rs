//! libFuzzer target: `cargo +nightly fuzz run rom` (the body is [`dqn_fuzz::rom`]).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    dqn_fuzz::rom(data);
});
