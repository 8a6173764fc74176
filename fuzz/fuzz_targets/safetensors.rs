//! libFuzzer target: `cargo +nightly fuzz run safetensors` (the body is [`dqn_fuzz::safetensors`]).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    dqn_fuzz::safetensors(data);
});
