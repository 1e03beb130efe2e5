//! Any text given to the scenario loader gives a scenario or a located error, never a panic
//! (parse: RON syntax and types; validate: ranges and consistency; locate: the error's
//! line and column).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        match mxer::scenario::parse(text, "fuzz.ron") {
            Ok(s) => {
                // A loaded scenario must also describe itself without panicking.
                let _ = (s.name().len(), s.description().len(), s.workbench().title());
            }
            Err(e) => {
                let _ = (e.to_string(), e.summary());
            }
        }
    }
});
