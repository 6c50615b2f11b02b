//! Hostile input never panics or overflows the stack, and always ends in a
//! diagnostic. These run on the test harness's ordinary threads.

mod common;

// The fuzzers' rules for sound diagnostics, which pipeline.rs shares with them.
#[path = "common/pipeline.rs"]
#[allow(dead_code)]
mod pipeline;
#[path = "common/scene_gen.rs"]
#[allow(dead_code)]
mod scene_gen;

use std::time::{Duration, Instant};

use imp4::check::{check_source, Checked};
use imp4::diagnostics::Problem;
use imp4::syntax::SyntaxError;
use proptest::prelude::*;

use common::rendered;
use pipeline::assert_diagnostics_sound;

/// A scene whose only surface's field is `field`.
fn scene_with_field(field: &str) -> String {
    format!(
        "surface s {{ f(x, y, z, w) = {field}; domain = box(-2, 2); }}\n\
         camera {{ from = (0, 0, 0, 5); to = (0, 0, 0, 0); }}\n\
         light point {{ position = (4, 4, 4, 4); }}\n"
    )
}

fn is_too_deep(problem: &Problem) -> bool {
    matches!(problem, Problem::Syntax(SyntaxError::TooDeep { .. }))
}

/// Checks `text` and requires at least one error, with sound spans.
fn check_with_errors(text: &str) -> Checked {
    let checked = check_source("hostile.imp4", text);
    assert!(checked.has_errors(), "no error reported");
    assert_diagnostics_sound(&checked);
    checked
}

/// The one error is "nested too deeply": nothing cascades from it.
fn assert_too_deep(text: &str) {
    let checked = check_with_errors(text);
    assert!(
        matches!(checked.problems.as_slice(), [p] if is_too_deep(p)),
        "{}",
        rendered(&checked)
    );
}

#[test]
fn ten_thousand_parentheses_are_only_grouping() {
    let field = format!("{}x{} - 1", "(".repeat(10_000), ")".repeat(10_000));
    let checked = check_source("parens.imp4", &scene_with_field(&field));
    assert!(!checked.has_errors(), "{}", rendered(&checked));
}

#[test]
fn ten_thousand_unary_minuses_are_too_deep() {
    assert_too_deep(&scene_with_field(&format!("{}x", "- ".repeat(10_000))));
}

#[test]
fn ten_thousand_nested_calls_are_too_deep() {
    let field = format!("{}x{}", "sin(".repeat(10_000), ")".repeat(10_000));
    assert_too_deep(&scene_with_field(&field));
}

#[test]
fn a_hundred_thousand_term_sum_is_one_flat_chain() {
    // A chain of `+` is one level deep however long (tests/long_chains.rs
    // evaluates and renders such chains); only real nesting counts.
    let checked = check_source(
        "sum.imp4",
        &scene_with_field(&vec!["x"; 100_000].join(" + ")),
    );
    assert!(!checked.has_errors(), "{}", rendered(&checked));
}

#[test]
fn ten_thousand_nested_sums_are_too_deep() {
    let field = format!("{}x{}", "x + (".repeat(10_000), ")".repeat(10_000));
    assert_too_deep(&scene_with_field(&field));
}

#[test]
fn expressions_at_the_depth_limit_are_accepted() {
    // 255 minuses over a leaf: depth 256, the limit, is still fine.
    let depth = imp4::syntax::ast::MAX_EXPR_DEPTH as usize;
    let field = format!("{}x", "-".repeat(depth - 1));
    let checked = check_source("deep.imp4", &scene_with_field(&field));
    assert!(!checked.has_errors(), "{}", rendered(&checked));
    assert_too_deep(&scene_with_field(&format!("-{field}")));
}

/// A deterministic generator (xorshift64*), so that failures reproduce.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Checks a file holding `bytes` (the only way to give the checker bytes).
fn check_bytes(bytes: &[u8]) -> Checked {
    let file = tempfile_path();
    std::fs::write(&file, bytes).unwrap();
    let checked = imp4::check::check_file(&file).unwrap();
    std::fs::remove_file(&file).unwrap();
    checked
}

/// A file name no other test of this run uses.
fn tempfile_path() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("imp4-bytes-{}-{n}.imp4", std::process::id()))
}

const MEGABYTE: usize = 1 << 20;

/// Checks a large input, which must finish in a sane time even in a debug build.
fn check_large(text: &str) {
    let start = Instant::now();
    let checked = check_with_errors(text);
    let elapsed = start.elapsed();
    assert!(
        elapsed < Duration::from_secs(20),
        "checking {} bytes took {elapsed:?}",
        text.len()
    );
    // Past the cap nothing more is reported, from the parser or the checker.
    let cap = checked
        .problems
        .iter()
        .find(|p| matches!(p, Problem::Syntax(SyntaxError::TooManyErrors { .. })))
        .unwrap_or_else(|| panic!("no error cap in {} problems", checked.problems.len()))
        .span();
    let syntax = checked
        .problems
        .iter()
        .filter(|p| matches!(p, Problem::Syntax(_)));
    assert_eq!(syntax.count(), imp4::syntax::MAX_ERRORS_PER_FILE + 1);
    assert!(checked.problems.iter().all(|p| p.span().start <= cap.start));
}

#[test]
fn a_megabyte_of_random_printable_garbage() {
    let mut random = Random(0x1234_5678_9ABC_DEF1);
    let text: String = (0..MEGABYTE)
        .map(|_| char::from(b' ' + random.below(95) as u8))
        .collect();
    check_large(&text);
}

#[test]
fn a_megabyte_of_random_bytes_is_invalid_utf8() {
    let mut random = Random(0xDEAD_BEEF_0BAD_CAFE);
    let bytes: Vec<u8> = (0..MEGABYTE).map(|_| random.next() as u8).collect();
    let checked = check_bytes(&bytes);
    assert!(checked.has_errors());
    assert_diagnostics_sound(&checked);
    assert!(checked
        .problems
        .iter()
        .any(|p| matches!(p, Problem::Syntax(SyntaxError::InvalidUtf8 { .. }))));
}

/// The language's tokens, for random but lexable input.
const VOCABULARY: &[&str] = &[
    "import",
    "const",
    "param",
    "fn",
    "let",
    "surface",
    "camera",
    "light",
    "render",
    "in",
    "x",
    "p",
    "f",
    "r",
    "sqrt",
    "min",
    "rgb",
    "box",
    "rotation",
    "phong",
    "xw",
    "point",
    "domain",
    "from",
    "to",
    "width",
    "float",
    "vec4",
    "0",
    "1",
    "800",
    "1.5",
    "2e-3",
    "30deg",
    "\"shapes\"",
    "\"./missing.imp4\"",
    "+",
    "-",
    "*",
    "/",
    "^",
    "=",
    ",",
    ";",
    ":",
    ".",
    "->",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    "// note\n",
    "/* block */",
];

fn random_tokens(random: &mut Random, bytes: usize) -> String {
    let mut text = String::with_capacity(bytes + 32);
    while text.len() < bytes {
        text.push_str(VOCABULARY[random.below(VOCABULARY.len())]);
        text.push(' ');
    }
    text
}

#[test]
fn a_megabyte_of_random_tokens() {
    let text = random_tokens(&mut Random(0x0F0F_1234_AAAA_5555), MEGABYTE);
    check_large(&text);
}

#[test]
fn empty_and_comment_only_files_report_the_missing_scene() {
    for text in ["", "// only a comment\n/* and a block\n comment */\n"] {
        let checked = check_with_errors(text);
        let report = rendered(&checked);
        assert!(report.contains("no `surface`"), "{report}");
        assert!(report.contains("no `camera`"), "{report}");
    }
}

#[test]
fn invalid_utf8_is_reported_where_it_starts() {
    let checked = check_bytes(b"const caf\xe9 = 1;\n");
    assert_diagnostics_sound(&checked);
    match checked.problems.as_slice() {
        [Problem::Syntax(SyntaxError::InvalidUtf8 { span })] => assert_eq!(span.start, 9),
        other => panic!("expected one invalid UTF-8 error, found {other:?}"),
    }
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let checked = check_source("random.imp4", &String::from_utf8_lossy(&bytes));
        assert_diagnostics_sound(&checked);
    }

    #[test]
    fn random_token_sequences_never_panic(
        tokens in proptest::collection::vec(proptest::sample::select(VOCABULARY), 0..200)
    ) {
        let checked = check_source("tokens.imp4", &tokens.join(" "));
        assert_diagnostics_sound(&checked);
    }
}
