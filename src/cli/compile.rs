//! `imp4c SCENE`: compiles a scene and emits what was asked for.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use crate::codegen::wgsl::{shader_nodes, validate, MAX_SHADER_NODES};
use crate::codegen::{emit_rust_from, emit_wgsl};
use crate::deriv::gradient;
use crate::diagnostics::Sources;
use crate::ir::{infix, print_scene, Axis, Context, Field, NodeId, Scene};
use crate::render::rules::wgsl_options;

use super::flags::RenderArgs;
use super::render;
use super::{animate, mesh};
use super::{invalid_shader, load_scene, EXIT_INTERNAL, EXIT_USAGE};

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum Emit {
    /// The checked, inlined IR in its text form.
    Ir,
    /// Each surface's F and its four partial derivatives, in infix form, with DAG sizes.
    Gradient,
    /// A Rust module with each surface's F at a point, over a box (interval
    /// extension) and with its gradient; see `imp4::codegen::rust`.
    Rust,
    /// The GPU backend's ray-cast compute shader for this scene, validated
    /// by naga unless it is too large for the GPU backend; see
    /// `imp4::codegen::wgsl`.
    Wgsl,
}

#[derive(Args, Debug)]
pub struct CompileArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// Print an intermediate form on standard output instead of rendering.
    #[arg(long, value_enum)]
    pub emit: Option<Emit>,
    #[command(flatten)]
    pub render: RenderArgs,
}

pub fn compile_command(args: &CompileArgs) -> u8 {
    if let Some(emit) = args.emit {
        let unused = args.render.given();
        if !unused.is_empty() {
            let kind = emit.to_possible_value().expect("no variant is skipped");
            eprintln!(
                "error: --emit {} prints the compiled scene and renders nothing, so {} would \
                 have no effect; drop {}, or drop --emit to render",
                kind.get_name(),
                unused.join(", "),
                if unused.len() == 1 { "it" } else { "them" }
            );
            return EXIT_USAGE;
        }
    }
    let (scene, sources) = match load_scene(&args.scene) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    match args.emit {
        Some(Emit::Ir) => print!("{}", print_scene(&scene)),
        Some(Emit::Gradient) => print!("{}", gradient_report(&scene)),
        Some(Emit::Rust) => print!("{}", emit_rust_from(&scene, Some(&args.scene))),
        Some(Emit::Wgsl) => {
            let shader = emit_wgsl(&scene, Some(&args.scene), &wgsl_options());
            let nodes = shader_nodes(&scene);
            if nodes > MAX_SHADER_NODES {
                // No device is given this shader, and naga's WGSL front end
                // takes time quadratic in a function's length: about a
                // minute for a 100,000-factor product.
                eprintln!(
                    "note: not validated: the fields and their gradients have {nodes} nodes, \
                     more than the GPU backend compiles ({MAX_SHADER_NODES})"
                );
            } else if let Err(invalid) = validate(&shader) {
                eprintln!("{}", invalid_shader(&invalid));
                return EXIT_INTERNAL;
            }
            print!("{shader}");
        }
        None => return render_command(&args.render, &scene, &sources, &args.scene),
    }
    0
}

/// For each surface: the DAG sizes of F and of F with its gradient, then
/// F and the partials in readable infix form.
fn gradient_report(scene: &Scene) -> String {
    let names: Vec<String> = scene.params.iter().map(|p| p.name.clone()).collect();
    let mut out = String::new();
    for surface in &scene.surfaces {
        let (ctx, partials, sizes) = with_gradient(&surface.field);
        let root = surface.field.root;
        out += &format!(
            "surface {}: F has {} nodes; F and its gradient have {} nodes\n",
            surface.name, sizes.f, sizes.f_and_gradient
        );
        out += &format!("  F = {}\n", infix(&ctx, root, &names));
        for (axis, partial) in Axis::ALL.iter().zip(partials) {
            out += &format!("  dF/d{} = {}\n", axis.name(), infix(&ctx, partial, &names));
        }
    }
    out
}

/// The DAG sizes of a field, as `--emit gradient` and `imp4 info` report them.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(super) struct DagSizes {
    /// The nodes F depends on.
    pub f: usize,
    /// The nodes F and its four partials depend on together.
    pub f_and_gradient: usize,
}

/// A copy of `field`'s context with F's gradient added, the four partials
/// (x, y, z, w) and the DAG sizes.
pub(super) fn with_gradient(field: &Field) -> (Context, [NodeId; 4], DagSizes) {
    let mut ctx = field.context.clone();
    let root = field.root;
    let partials = gradient(&mut ctx, root);
    let mut all = vec![root];
    all.extend(partials);
    let sizes = DagSizes {
        f: ctx.reachable(root).len(),
        f_and_gradient: ctx.reachable_from(&all).len(),
    };
    (ctx, partials, sizes)
}

/// Renders `scene` (read from `scene_path`, its text in `sources`) as the
/// flags say.
fn render_command(args: &RenderArgs, scene: &Scene, sources: &Sources, scene_path: &Path) -> u8 {
    if args.mesh_depth.is_some() && args.mesh.is_none() {
        eprintln!("error: --mesh-depth needs --mesh OUT.EXT");
        return EXIT_USAGE;
    }
    // A region is a still's part, which --skip-existing may leave as it is.
    let result = if args.animation.is_set() && args.region.is_none() {
        animate::run(args, scene, sources)
    } else if let Some(path) = &args.mesh {
        mesh::run(args, scene, sources, path, || {
            render::run(args, scene, sources, scene_path)
        })
    } else {
        render::run(args, scene, sources, scene_path)
    };
    match result {
        Ok(()) => 0,
        Err(failure) => {
            eprintln!("{}", failure.message);
            failure.code
        }
    }
}
