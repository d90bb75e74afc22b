//! Fuzz target `mcap`: arbitrary bytes through objloc's reader (see ../parsers.rs).
#![no_main]

#[path = "../parsers.rs"]
mod parsers;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = parsers::parse("mcap", data, &parsers::scratch_dir());
});
