//! The lexer on arbitrary text: it never panics, every token and error
//! span lies inside the text on character boundaries, and tokens come in
//! order without overlapping.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let text = String::from_utf8_lossy(bytes);
    let (tokens, errors) = imp4::syntax::lexer::lex(0, &text);
    let mut end = 0;
    for (start, _, stop) in &tokens {
        assert!(
            end <= *start && start <= stop,
            "token {start}..{stop} after {end}"
        );
        assert!(
            text.get(*start..*stop).is_some(),
            "token {start}..{stop} off a boundary"
        );
        end = *stop;
    }
    for error in &errors {
        assert!(text.get(error.span().range()).is_some(), "{error:?}");
    }
});
