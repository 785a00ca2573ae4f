#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| touchline_sim::fuzzing::agent_configs(data));
