//! The corpus of wrong scenes in tests/errors/: one file per kind of error.
//! Each file's rendered diagnostics are snapshot-tested, so a change in
//! what is reported, where, or in which words shows up in review.

mod common;

use imp4::diagnostics::Problem;

use common::{check_relative, imp4_files, rendered};

#[test]
fn every_wrong_scene_reports_errors_as_in_its_snapshot() {
    let files = imp4_files("tests/errors");
    assert!(files.len() >= 40, "the corpus is missing: {files:?}");
    for file in files {
        let checked = check_relative(&file);
        let report = rendered(&checked);
        assert!(checked.has_errors(), "{file} checks clean:\n{report}");
        assert!(checked.scene.is_none(), "{file} has errors but a scene");
        let name = file
            .trim_start_matches("tests/errors/")
            .trim_end_matches(".imp4");
        insta::assert_snapshot!(name, report);
    }
}

#[test]
fn syntax_errors_in_separate_items_are_all_reported() {
    let checked = check_relative("tests/errors/syntax_errors.imp4");
    let lines: Vec<usize> = checked
        .problems
        .iter()
        .filter(|p| matches!(p, Problem::Syntax(_)))
        .map(|p| checked.sources.line_column(p.span().file, p.span().start).0)
        .collect();
    // One in the const, one in the fn, one in the surface, one in render.
    assert_eq!(lines, [2, 3, 4, 7], "\n{}", rendered(&checked));
}

#[test]
fn a_scene_given_as_text_imports_only_the_standard_library() {
    let text = "import \"shapes\";\nimport \"./rings\";\n\
                surface s { f(p) = hypersphere(p, 0.5); domain = box(-1, 1); }\n\
                camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); }\n\
                light point { position = (3, 3, 3, 0); }\n";
    let checked = imp4::check::check_text("text.imp4", text);
    let report = rendered(&checked);
    assert_eq!(checked.problems.len(), 1, "{report}");
    assert!(
        report.starts_with("error: cannot import `./rings`\n  ┌─ text.imp4:2:8"),
        "{report}"
    );
    assert!(
        report.contains("a scene given as text imports only the standard library"),
        "{report}"
    );
    // As a file's text, the same import is looked for beside the file.
    let checked = imp4::check::check_source("text.imp4", text);
    assert!(!rendered(&checked).contains("given as text"));
}
