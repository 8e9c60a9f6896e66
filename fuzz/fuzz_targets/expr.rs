//! The expression language on arbitrary bytes: parsing, printing, re-parsing and conversion to
//! the symbolic engine never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pdac_codegen::spec::parse_expr;
use pdac_codegen::sym::Arena;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(expr) = parse_expr(text) else {
        return;
    };
    // What prints parses back to the same text.
    let shown = expr.to_string();
    let again = parse_expr(&shown).expect("printed expression parses");
    assert_eq!(again.to_string(), shown);
    let mut arena = Arena::new();
    let _ = expr.to_sym(&mut arena, &mut |name, a| Some(a.var(name)));
});
