//! libFuzzer target: `cargo +nightly fuzz run checkpoint` (the body is [`dqn_fuzz::checkpoint`]).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    dqn_fuzz::checkpoint(data);
});
