//! The parser on arbitrary bytes (invalid UTF-8 included): it never
//! panics or overflows the stack, and every error's span lies inside the
//! text as the diagnostics show it.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    // The checker parses on a thread with a large stack; so does this.
    let (_, errors) = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .stack_size(64 << 20)
            .spawn_scoped(scope, || imp4::syntax::parse_bytes(0, bytes))
            .unwrap()
            .join()
            .unwrap()
    });
    let shown = String::from_utf8_lossy(bytes);
    for error in &errors {
        assert!(shown.get(error.span().range()).is_some(), "{error:?}");
    }
    assert!(errors.len() <= imp4::syntax::MAX_ERRORS_PER_FILE + 1);
});
