//! Long sums and products, as computer algebra systems export them: chains
//! of `+ - * /` of any length check, compile and render (issue 9). Only real
//! nesting counts toward the parser's depth limit (front_end_robustness.rs
//! has the deep cases), and no phase recurses on a chain's length: every
//! test here runs on the harness's ordinary threads, and the emitters run
//! in the `imp4c` binary on its main thread.
//!
//! Ground truth: a hypersphere's field split into many terms must draw the
//! hypersphere, pixel for pixel.

mod common;

use std::process::Command;

use imp4::check::check_source;
use imp4::ir::Scene;
use imp4::render::{Overrides, Picture, Renderer};
use proptest::prelude::*;

use common::rendered;

/// A scene around one field of x, y, z, w, drawn at `side` x `side`.
fn scene_text(field: &str, side: u32) -> String {
    format!(
        "surface s {{\n    f(x, y, z, w) = {field};\n    domain = box(-1.5, 1.5);\n}}\n\
         camera {{ from = (0.3, 0.2, 0, 4); to = (0, 0, 0, 0); }}\n\
         light point {{ position = (4, 4, 4, 4); }}\n\
         render {{ width = {side}; height = {side}; tree_depth = 2; samples = 24; }}\n"
    )
}

fn check_clean(text: &str) -> Scene {
    let checked = check_source("chain.imp4", text);
    assert!(!checked.has_errors(), "{}", rendered(&checked));
    checked.scene.expect("a clean scene")
}

fn render(scene: &Scene) -> Picture {
    let renderer = Renderer::new(scene, scene.default_params(), Overrides::default()).unwrap();
    renderer.render_cpu(&|| ()).0
}

fn hits(picture: &Picture) -> usize {
    picture.depth.iter().filter(|d| d.is_finite()).count()
}

/// The same picture, bit for bit: the same pixels hit at the same depths,
/// in the same colours.
fn assert_same_picture(picture: &Picture, expected: &Picture, what: &str) {
    assert_eq!(picture.color.len(), expected.color.len());
    assert!(
        hits(expected) > expected.depth.len() / 10,
        "{what}: too few hits to compare"
    );
    for (index, (&d, &e)) in picture.depth.iter().zip(&expected.depth).enumerate() {
        assert_eq!(
            d.to_bits(),
            e.to_bits(),
            "{what}: pixel {index}: depth {d}, expected {e}"
        );
        let (c, f) = (picture.color[index], expected.color[index]);
        assert_eq!(c, f, "{what}: pixel {index}: colour");
    }
}

/// x*x + y*y + z*z + w*w - 1, the unit hypersphere, as the terms
/// `k*x*x` (a quarter of the terms for each axis, in turn) and `- k`.
fn split_hypersphere(squares: usize, constants: usize) -> String {
    assert_eq!(squares % 4, 0);
    let c = 4.0 / squares as f64;
    let k = 1.0 / constants as f64;
    let mut text = String::with_capacity(24 * (squares + constants));
    for i in 0..squares {
        let axis = ["x", "y", "z", "w"][i % 4];
        if i > 0 {
            text.push_str(" + ");
        }
        text.push_str(&format!("{c:e}*{axis}*{axis}"));
    }
    for _ in 0..constants {
        text.push_str(&format!(" - {k:e}"));
    }
    text
}

fn hypersphere_picture(side: u32) -> Picture {
    render(&check_clean(&scene_text("x*x + y*y + z*z + w*w - 1", side)))
}

#[test]
fn the_hypersphere_in_300_terms_draws_the_hypersphere() {
    let scene = check_clean(&scene_text(&split_hypersphere(296, 4), 32));
    assert_same_picture(&render(&scene), &hypersphere_picture(32), "300 terms");
}

#[test]
fn the_hypersphere_in_100000_terms_draws_the_hypersphere() {
    let scene = check_clean(&scene_text(&split_hypersphere(96_000, 4_000), 16));
    assert!(scene.surfaces[0].field.size() > 100_000);
    assert_same_picture(&render(&scene), &hypersphere_picture(16), "100,000 terms");
}

/// The monomials x^i y^j z^k w^l of degree at most 7, lowest degree first:
/// more than 300 of them.
/// A long function called once: its own check and its call fit the
/// budget that grows with the scene's tokens (the field's value is
/// sum k*x, k < 100,000, so F(x) = 4999950000 x - 1).
#[test]
fn a_100000_term_function_called_once_checks() {
    let terms: Vec<String> = (0..100_000).map(|k| format!("{k} * x")).collect();
    let text = format!(
        "fn big(x: float) -> float {{ {} }}\n{}",
        terms.join(" + "),
        scene_text("big(x) - 1", 16)
    );
    let scene = check_clean(&text);
    let field = &scene.surfaces[0].field;
    let value = field
        .context
        .eval_point(field.root, [1e-9, 0.0, 0.0, 0.0], &[]);
    assert!(
        (value - (4_999_950_000.0 * 1e-9 - 1.0)).abs() < 1e-9,
        "{value}"
    );
}

fn monomials() -> Vec<[i32; 4]> {
    let mut all = Vec::new();
    for degree in 0..=7 {
        for i in (0..=degree).rev() {
            for j in (0..=degree - i).rev() {
                for k in (0..=degree - i - j).rev() {
                    all.push([i, j, k, degree - i - j - k]);
                }
            }
        }
    }
    all
}

/// A 300-term polynomial written as a computer algebra system exports it
/// (`-1.001*x^0*y^0*z^0*w^0 + 0.0009*x^1*y^0*z^0*w^0 - ...`): the unit
/// hypersphere plus terms of at most 0.001 of every monomial up to degree
/// 6 and 90 of degree 7 (tests/hostile/polynomial_300_terms.imp4 is one
/// like it). Returns the text and the terms as (coefficient, exponents).
fn polynomial_300() -> (String, Vec<(f64, [i32; 4])>) {
    let terms: Vec<(f64, [i32; 4])> = monomials()
        .into_iter()
        .take(300)
        .enumerate()
        .map(|(n, e)| {
            let small = 0.001 * ((n * 37 % 19) as f64 - 9.5) / 9.5;
            let unit = match e {
                [0, 0, 0, 0] => -1.0,
                _ if e.iter().sum::<i32>() == 2 && e.contains(&2) => 1.0,
                _ => 0.0,
            };
            (unit + small, e)
        })
        .collect();
    let mut text = String::new();
    for (n, (c, [i, j, k, l])) in terms.iter().enumerate() {
        let sign = match (n, *c < 0.0) {
            (0, true) => "-",
            (0, false) => "",
            (_, true) => " - ",
            (_, false) => " + ",
        };
        let c = c.abs();
        text.push_str(&format!("{sign}{c}*x^{i}*y^{j}*z^{k}*w^{l}"));
    }
    (text, terms)
}

#[test]
fn a_300_term_polynomial_evaluates_as_its_terms_and_renders() {
    let (text, terms) = polynomial_300();
    assert_eq!(terms.len(), 300);
    let scene = check_clean(&scene_text(&text, 32));
    let field = &scene.surfaces[0].field;
    let points: [[f64; 4]; 3] = [[0.3, -0.7, 0.2, 0.5], [1.2, 0.1, -1.4, 0.9], [0.0; 4]];
    for p in points {
        let (mut sum, mut scale) = (0.0, 0.0);
        for (c, e) in &terms {
            let term = c * (0..4).map(|a| p[a].powi(e[a])).product::<f64>();
            sum += term;
            scale += term.abs();
        }
        let value = field.eval_point(p, &[]);
        assert!(
            (value - sum).abs() <= 1e-12 * scale,
            "F{p:?} = {value}, the terms sum to {sum}"
        );
    }
    let picture = render(&scene);
    assert!(hits(&picture) > 100, "{} hits", hits(&picture));
}

/// The hypersphere times 100,000 factors `(1 + c*x)`, each within 2e-5 of
/// 1 on the domain, so the product is positive and the zero set is the
/// hypersphere's. Returns the text and the factors as (c, axis).
fn long_product() -> (String, Vec<(f64, usize)>) {
    let factors: Vec<(f64, usize)> = (0..100_000)
        .map(|n| ((n % 97 + 1) as f64 * 1e-7, n % 4))
        .collect();
    let mut text = String::from("(x*x + y*y + z*z + w*w - 1)");
    for (c, axis) in &factors {
        text.push_str(&format!(" * (1 + {c:e}*{})", ["x", "y", "z", "w"][*axis]));
    }
    (text, factors)
}

#[test]
fn a_100000_factor_product_checks_evaluates_emits_and_renders() {
    let (text, factors) = long_product();
    let scene = check_clean(&scene_text(&text, 16));
    let field = &scene.surfaces[0].field;
    assert!(field.size() > 100_000);
    let p = [0.4, -0.3, 0.6, 0.2];
    let mut expected: f64 = p.iter().map(|a| a * a).sum::<f64>() - 1.0;
    for (c, axis) in &factors {
        expected *= 1.0 + c * p[*axis];
    }
    let value = field.eval_point(p, &[]);
    assert!(
        (value - expected).abs() <= 1e-12 * expected.abs(),
        "F = {value}, expected {expected}"
    );

    let rust = imp4::codegen::emit_rust(&scene);
    assert!(rust.contains("pub fn s_point(") && rust.contains("pub fn s_gradient("));
    // The generated text is linear in the DAG: a `let` per 80 characters or so.
    assert!(rust.len() < 400 * field.size(), "{} bytes", rust.len());

    let picture = render(&scene);
    let sphere = hypersphere_picture(16);
    assert!(hits(&sphere) > 0);
    assert_eq!(
        picture
            .depth
            .iter()
            .map(|d| d.is_finite())
            .collect::<Vec<_>>(),
        sphere
            .depth
            .iter()
            .map(|d| d.is_finite())
            .collect::<Vec<_>>(),
        "the product's zero set is the hypersphere's"
    );
}

/// Runs `imp4c` on `text` with `args`, requiring success; returns its
/// standard output and standard error.
fn imp4c(text: &str, args: &[&str]) -> (String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("chain.imp4");
    std::fs::write(&path, text).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .arg(&path)
        .args(args)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "imp4c {args:?}: {stderr}");
    (String::from_utf8(output.stdout).unwrap(), stderr)
}

#[test]
fn imp4c_emits_a_100000_term_sum_as_ir_gradient_rust_and_wgsl() {
    // Distinct terms, so that the DAG is as long as the text.
    let terms: Vec<String> = (0..100_000)
        .map(|n| format!("{}*{}", n + 1, ["x", "y", "z", "w"][n % 4]))
        .collect();
    let text = scene_text(&format!("{} - 1", terms.join(" - ")), 8);

    let (ir, _) = imp4c(&text, &["--emit", "ir"]);
    let nodes = ir
        .lines()
        .filter(|l| l.trim_start().starts_with('%'))
        .count();
    assert!(nodes > 200_000, "{nodes} IR nodes");

    let (gradient, _) = imp4c(&text, &["--emit", "gradient"]);
    let line = |start: &str| {
        let line = gradient.lines().find(|l| l.trim_start().starts_with(start));
        line.unwrap_or_else(|| panic!("no {start} in the gradient report"))
    };
    assert!(line("F = ").len() > 4 * 100_000, "F is printed in full");
    // dF/dx = 1 - (5 + 9 + ... + 99997): the chain rule's constants fold.
    let dx: f64 = line("dF/dx = ")["  dF/dx = ".len()..].parse().unwrap();
    assert_eq!(
        dx,
        1.0 - (1..25_000).map(|k| 4.0 * k as f64 + 1.0).sum::<f64>()
    );

    let (rust, _) = imp4c(&text, &["--emit", "rust"]);
    assert!(rust.contains("pub fn s_interval("));

    // Far past what the GPU backend compiles, so printed unvalidated.
    let (wgsl, note) = imp4c(&text, &["--emit", "wgsl"]);
    assert!(wgsl.contains("fn s_gradient("));
    assert!(note.contains("not validated"), "{note}");
}

#[test]
fn a_chain_of_100000_bad_terms_reports_each_in_a_window_of_its_line() {
    let field = vec!["q"; 100_000].join(" + ");
    let checked = check_source("unknown.imp4", &scene_text(&field, 8));
    assert!(checked.has_errors());
    assert_eq!(checked.problems.len(), 100_000);
    // Each diagnostic quotes a window of the 400 kB line, not all of it.
    let report = rendered(&checked);
    assert!(report.len() < 100_000 * 600, "{} bytes", report.len());
}

/// A term of a random expression: a factor chain, as text two ways.
#[derive(Clone, Debug)]
enum Term {
    Leaf(&'static str),
    Neg(Box<Term>),
    Square(Box<Term>),
    /// A parenthesized sum of products: `first op term op term ...`.
    Sum(Vec<Vec<(char, Term)>>),
}

/// The source text of `term`. `nest` writes every chain of more than two
/// terms as the left-nested binary operations it means, fully
/// parenthesized: `((a + b) - c)` for `a + b - c`.
fn write(term: &Term, nest: bool, out: &mut String) {
    match term {
        Term::Leaf(leaf) => out.push_str(leaf),
        Term::Neg(inner) => {
            out.push('-');
            write(inner, nest, out);
        }
        Term::Square(inner) => {
            out.push('(');
            write(inner, nest, out);
            out.push_str(")^2");
        }
        Term::Sum(products) => {
            let chain: Vec<(char, String)> = products
                .iter()
                .map(|factors| {
                    let mut text = String::new();
                    write_chain(factors, nest, &mut text);
                    (factors[0].0, text)
                })
                .collect();
            out.push('(');
            write_links(&chain, nest, out);
            out.push(')');
        }
    }
}

/// A product chain `f0 op1 f1 op2 f2 ...` (the first op is the sum's).
fn write_chain(factors: &[(char, Term)], nest: bool, out: &mut String) {
    let links: Vec<(char, String)> = factors
        .iter()
        .enumerate()
        .map(|(n, (op, factor))| {
            let mut text = String::new();
            write(factor, nest, &mut text);
            (if n == 0 { '+' } else { *op }, text)
        })
        .collect();
    write_links(&links, nest, out);
}

/// `t0 op1 t1 op2 t2 ...` from `(_, t0), (op1, t1), ...`, flat or nested.
fn write_links(links: &[(char, String)], nest: bool, out: &mut String) {
    if nest {
        out.push_str(&"(".repeat(links.len() - 1));
    }
    for (n, (op, text)) in links.iter().enumerate() {
        if n > 0 {
            out.push_str(&format!(" {op} "));
        }
        out.push_str(text);
        if nest && n > 0 {
            out.push(')');
        }
    }
}

/// A sum of up to 12 products of up to 6 factors drawn from `factor`.
fn sum_of(factor: impl Strategy<Value = Term> + Clone) -> impl Strategy<Value = Term> {
    let product = prop::collection::vec((prop::sample::select(vec!['*', '/']), factor), 1..6);
    prop::collection::vec(product, 1..12).prop_map(|mut products| {
        // The sum's ops ride on each product's first factor.
        for (n, product) in products.iter_mut().enumerate() {
            product[0].0 = if n % 3 == 2 { '-' } else { '+' };
        }
        Term::Sum(products)
    })
}

/// A random chain whose factors nest chains, negations and squares.
fn chain() -> impl Strategy<Value = Term> {
    let leaf = prop::sample::select(vec!["x", "y", "z", "w", "1", "2", "0.5", "3.25", "7"])
        .prop_map(Term::Leaf);
    let factor = leaf.prop_recursive(2, 48, 12, |inner| {
        prop_oneof![
            2 => sum_of(inner.clone()),
            1 => inner.clone().prop_map(|t| Term::Neg(Box::new(t))),
            1 => inner.prop_map(|t| Term::Square(Box::new(t))),
        ]
    });
    sum_of(factor)
}

/// F of a scene whose field is `field`, at a few points.
fn values(field: &str) -> Vec<u64> {
    let checked = check_source("prop.imp4", &scene_text(field, 8));
    assert!(!checked.has_errors(), "{field}\n{}", rendered(&checked));
    let field = &checked.scene.unwrap().surfaces[0].field;
    [[0.3, -1.1, 0.7, 2.0], [-0.4, 0.25, 1.5, -0.9]]
        .iter()
        .map(|&p| {
            let v = field.eval_point(p, &[]);
            if v.is_nan() {
                f64::NAN.to_bits()
            } else {
                v.to_bits()
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn a_chain_means_its_left_nested_binary_operations(term in chain()) {
        let (mut flat, mut nested) = (String::new(), String::new());
        write(&term, false, &mut flat);
        write(&term, true, &mut nested);
        prop_assert_eq!(values(&flat), values(&nested), "{} vs {}", flat, nested);
    }
}
