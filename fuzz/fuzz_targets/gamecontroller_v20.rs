#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| touchline_net::fuzzing::gamecontroller_v20(data));
