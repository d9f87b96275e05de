mod bad_input_catalogue;
mod demo_clean;
mod fuzz_regressions;
