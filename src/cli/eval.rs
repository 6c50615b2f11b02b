//! `imp4 eval SCENE`: F and its gradient at a point, or F's interval
//! enclosure over a box, for people inspecting their functions.

use std::path::PathBuf;

use clap::{ArgGroup, Args};
use serde_json::json;

use crate::eval::{gradient_tape, IntervalEvaluator, PointEvaluator, Tape};
use crate::interval::Interval;
use crate::ir::Surface;

use super::params::param_values;
use super::{load_scene, EXIT_USAGE};

#[derive(Args, Debug)]
#[command(group(ArgGroup::new("where").required(true).args(["point", "corners"])))]
pub struct EvalArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// The surface whose F to evaluate (default: the first).
    #[arg(long)]
    pub surface: Option<String>,
    /// Set a param, as NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// Evaluate F and its gradient at x,y,z,w.
    #[arg(long, value_name = "X,Y,Z,W", allow_hyphen_values = true)]
    pub point: Option<String>,
    /// Enclose F over the box x0,x1,y0,y1,z0,z1,w0,w1.
    #[arg(
        long = "box",
        value_name = "X0,X1,Y0,Y1,Z0,Z1,W0,W1",
        allow_hyphen_values = true
    )]
    pub corners: Option<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn eval_command(args: &EvalArgs) -> u8 {
    let scene = match load_scene(&args.scene) {
        Ok((scene, _)) => scene,
        Err(code) => return code,
    };
    let surface = match &args.surface {
        None => &scene.surfaces[0],
        Some(name) => match scene.surface(name) {
            Some(surface) => surface,
            None => {
                let names: Vec<&str> = scene.surfaces.iter().map(|s| s.name.as_str()).collect();
                eprintln!(
                    "error: no surface `{name}`; the scene has {}",
                    names.join(", ")
                );
                return EXIT_USAGE;
            }
        },
    };
    let params = match param_values(&scene, &args.sets) {
        Ok(params) => params,
        Err(message) => {
            eprintln!("error: {message}");
            return EXIT_USAGE;
        }
    };
    let result = match (&args.point, &args.corners) {
        (Some(point), _) => {
            numbers::<4>(point, "--point").map(|p| at_point(surface, p, &params, args.json))
        }
        (_, Some(corners)) => {
            numbers::<8>(corners, "--box").and_then(|b| over_box(surface, b, &params, args.json))
        }
        (None, None) => Err("give --point or --box".to_string()),
    };
    match result {
        Ok(text) => {
            println!("{text}");
            0
        }
        Err(message) => {
            eprintln!("error: {message}");
            EXIT_USAGE
        }
    }
}

/// Parses exactly `N` comma-separated finite numbers.
fn numbers<const N: usize>(text: &str, flag: &str) -> Result<[f64; N], String> {
    let parsed: Result<Vec<f64>, _> = text.split(',').map(|s| s.trim().parse::<f64>()).collect();
    match parsed {
        Ok(values) if values.len() == N && values.iter().all(|v| v.is_finite()) => {
            Ok(values.try_into().expect("length checked"))
        }
        _ => Err(format!(
            "{flag} takes {N} comma-separated finite numbers, not `{text}`"
        )),
    }
}

fn at_point(surface: &Surface, point: [f64; 4], params: &[f64], json: bool) -> String {
    let mut evaluator = PointEvaluator::new(gradient_tape(&surface.field));
    let out = evaluator.eval(point, params);
    let (value, gradient) = (out[0], [out[1], out[2], out[3], out[4]]);
    if json {
        json!({ "value": value, "gradient": gradient }).to_string()
    } else {
        let [x, y, z, w] = point;
        let [gx, gy, gz, gw] = gradient;
        format!("F({x}, {y}, {z}, {w}) = {value}\ngrad F = ({gx}, {gy}, {gz}, {gw})")
    }
}

/// F's interval enclosure over the box from `lo` to `hi`, or why the box
/// is not one (a side whose low end is above its high end).
pub fn enclose(
    surface: &Surface,
    lo: [f64; 4],
    hi: [f64; 4],
    params: &[f64],
) -> Result<Interval, String> {
    let mut sides = [Interval::point(0.0); 4];
    for (axis, side) in sides.iter_mut().enumerate() {
        let (lo, hi) = (lo[axis], hi[axis]);
        if lo > hi {
            return Err(format!(
                "side {} is [{lo}, {hi}], whose low end is above its high end",
                "xyzw".as_bytes()[axis] as char
            ));
        }
        *side = Interval::new(lo, hi);
    }
    let tape = Tape::new(&surface.field.context, &[surface.field.root]);
    Ok(IntervalEvaluator::new(tape).eval(sides, params)[0])
}

fn over_box(
    surface: &Surface,
    corners: [f64; 8],
    params: &[f64],
    json: bool,
) -> Result<String, String> {
    let lo = [0, 2, 4, 6].map(|i| corners[i]);
    let hi = [1, 3, 5, 7].map(|i| corners[i]);
    let enclosure = enclose(surface, lo, hi, params).map_err(|e| format!("--box: {e}"))?;
    Ok(if json {
        json!({ "lower": enclosure.lo, "upper": enclosure.hi }).to_string()
    } else {
        format!(
            "F over the box lies in [{}, {}]",
            enclosure.lo, enclosure.hi
        )
    })
}
