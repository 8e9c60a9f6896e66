//! The spec parser on arbitrary bytes: `parse_spec` returns a spec or clean errors, and the
//! symbols of an accepted spec convert without a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pdac_codegen::spec::parse_spec;
use pdac_codegen::sym::Arena;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match parse_spec(&text, None) {
        Ok(spec) => {
            let mut arena = Arena::new();
            let _ = spec.sym_table(&mut arena);
        }
        Err(e) => {
            // Rendering the errors (line and column lookups) must not panic either.
            let _ = e.to_string();
        }
    }
});
