//! imp4's build tasks, run as `cargo xtask TASK` (the alias is in
//! .cargo/config.toml), as wgpu's own are.
//!
//! `cargo xtask web [--serve] [--port N]` builds the browser playground
//! (docs/web.md) into `target/web/`: the wasm crate `web/` in the `web`
//! profile (release, optimised for size) for wasm32-unknown-unknown, its
//! JavaScript bindings through wasm-bindgen's library (the same version as
//! the crate's, so no CLI is installed), and the page's scripts bundled by
//! esbuild from web/node_modules (`npm ci` there first when it is
//! missing). `--serve` then serves the folder on 127.0.0.1.
//!
//! What holds: the site is `index.html`, `imp4.js` and `imp4_web_bg.wasm`,
//! written whole into a fresh folder that replaces `target/web/` only
//! once everything is built, so a failed build leaves the last site.

mod serve;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const USAGE: &str = "usage: cargo xtask web [--serve] [--port N]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

fn run(args: &[String]) -> Result<(), String> {
    let Some((task, rest)) = args.split_first() else {
        return Err(USAGE.into());
    };
    if task != "web" {
        return Err(format!("unknown task `{task}`\n{USAGE}"));
    }
    let mut serve = false;
    let mut port = 8000u16;
    let mut rest = rest.iter();
    while let Some(arg) = rest.next() {
        match arg.as_str() {
            "--serve" => serve = true,
            "--port" => {
                let value = rest.next().ok_or(USAGE)?;
                port = value
                    .parse()
                    .map_err(|_| format!("--port takes a port number, not `{value}`"))?;
            }
            _ => return Err(format!("unknown argument `{arg}`\n{USAGE}")),
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask/ is in the workspace")
        .to_path_buf();
    let target = target_dir(&root);
    let site = build_site(&root, &target)?;
    println!("built {}", site.join("index.html").display());
    if serve {
        serve::serve(&site, port)?;
    }
    Ok(())
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|dir| {
            if dir.is_absolute() {
                dir
            } else {
                root.join(dir)
            }
        })
        .unwrap_or_else(|| root.join("target"))
}

fn build_site(root: &Path, target: &Path) -> Result<PathBuf, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    run_command(
        Command::new(&cargo)
            .current_dir(root)
            .args(["build", "--package", "imp4-web", "--profile", "web"])
            .args(["--target", "wasm32-unknown-unknown"]),
        "the wasm build (is the target installed? `rustup target add wasm32-unknown-unknown`)",
    )?;
    let wasm = target.join("wasm32-unknown-unknown/web/imp4_web.wasm");
    let work = target.join("web-build");
    let fresh = target.join("web.new");
    for dir in [&work, &fresh] {
        if dir.exists() {
            std::fs::remove_dir_all(dir)
                .map_err(|e| format!("cannot clear {}: {e}", dir.display()))?;
        }
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot make {}: {e}", dir.display()))?;
    }
    wasm_bindgen_cli_support::Bindgen::new()
        .input_path(&wasm)
        .web(true)
        .map_err(|e| e.to_string())?
        .typescript(false)
        .generate(&work)
        .map_err(|e| format!("wasm-bindgen: {e}"))?;
    let js = root.join("web/js");
    for entry in std::fs::read_dir(&js).map_err(|e| format!("{}: {e}", js.display()))? {
        let path = entry.map_err(|e| e.to_string())?.path();
        copy(&path, &work.join(path.file_name().expect("a file")))?;
    }
    let esbuild = esbuild(root)?;
    let node_modules = root.join("web/node_modules");
    let bundle = |entry: &str, out: &Path| {
        run_command(
            Command::new(&esbuild)
                .current_dir(&work)
                .env("NODE_PATH", &node_modules)
                .arg(entry)
                .args(["--bundle", "--minify", "--format=iife", "--target=es2022"])
                .args(["--loader:.txt=text", "--loader:.css=text"])
                .arg(format!("--outfile={}", out.display())),
            "esbuild",
        )
    };
    bundle("worker.js", &work.join("worker.bundle.txt"))?;
    bundle("page.js", &fresh.join("imp4.js"))?;
    copy(
        &work.join("imp4_web_bg.wasm"),
        &fresh.join("imp4_web_bg.wasm"),
    )?;
    copy(&root.join("web/index.html"), &fresh.join("index.html"))?;
    let site = target.join("web");
    if site.exists() {
        std::fs::remove_dir_all(&site)
            .map_err(|e| format!("cannot replace {}: {e}", site.display()))?;
    }
    std::fs::rename(&fresh, &site).map_err(|e| format!("cannot write {}: {e}", site.display()))?;
    Ok(site)
}

/// web/node_modules' esbuild, installed from web/package-lock.json first
/// when it is missing.
fn esbuild(root: &Path) -> Result<PathBuf, String> {
    let web = root.join("web");
    let esbuild = web.join("node_modules/.bin/esbuild");
    if !esbuild.exists() {
        run_command(
            Command::new("npm")
                .current_dir(&web)
                .args(["ci", "--no-audit", "--no-fund"]),
            "npm ci in web/ (is Node.js installed?)",
        )?;
    }
    Ok(esbuild)
}

fn copy(from: &Path, to: &Path) -> Result<(), String> {
    std::fs::copy(from, to)
        .map(|_| ())
        .map_err(|e| format!("cannot copy {} to {}: {e}", from.display(), to.display()))
}

fn run_command(command: &mut Command, what: &str) -> Result<(), String> {
    let status = command
        .status()
        .map_err(|e| format!("cannot run {what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}
