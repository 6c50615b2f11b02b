//! `imp4 info SCENE [--json]`: what a scene contains, for people reading
//! a scene before they render it, and for scripts.
//!
//! In: a scene file, loaded and checked as every command loads it (a scene
//! with errors is exit code 1, an unreadable file 2). Out: on standard
//! output, an aligned text report or one JSON object (an [`Info`], whose
//! shape docs/language.md section 16 documents): each surface's DAG sizes,
//! domain and params; whether the GPU backend takes the scene; each param
//! with its default, its range and the parts of the scene it reaches; the
//! camera and its frame, the lights and the render settings at the params'
//! defaults.
//!
//! What holds: the text and the JSON are made from the same [`Info`], so
//! they say the same. The sizes are those `imp4c --emit gradient` prints;
//! the GPU verdict is the node count the GPU backend checks before it
//! compiles a shader (limits of a particular device, which `info` never
//! opens, aside); a param reaches a part exactly when one of the part's
//! nodes depends on the param's node.

use std::path::PathBuf;

use clap::Args;
use serde::Serialize;

use crate::codegen::wgsl::{shader_nodes, MAX_SHADER_NODES};
use crate::ir::settings;
use crate::ir::{Light, LightNodes, NodeId, ParamId, Projection, ProjectionNodes, Scene};
use crate::render::camera::Frame;

use super::compile::with_gradient;
use super::load_scene;

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn info_command(args: &InfoArgs) -> u8 {
    let scene = match load_scene(&args.scene) {
        Ok((scene, _)) => scene,
        Err(code) => return code,
    };
    let info = Info::of(&scene, args.scene.display().to_string());
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&info).expect("an Info is plain data")
        );
    } else {
        print!("{}", info.text());
    }
    0
}

/// The object `imp4 info --json` prints for `scene`, read from the file
/// named `name`: for front ends that want it as data (the Python module).
pub fn info_json(scene: &Scene, name: &str) -> serde_json::Value {
    serde_json::to_value(Info::of(scene, name.to_string())).expect("an Info is plain data")
}

/// Everything `imp4 info` reports; the JSON object is this, serialized.
#[derive(Debug, Serialize)]
struct Info {
    scene: String,
    surfaces: Vec<SurfaceInfo>,
    gpu: GpuInfo,
    params: Vec<ParamInfo>,
    camera: CameraInfo,
    lights: Vec<LightInfo>,
    render: RenderInfo,
}

#[derive(Debug, Serialize)]
struct SurfaceInfo {
    name: String,
    f_nodes: usize,
    f_and_gradient_nodes: usize,
    domain: DomainInfo,
    params: Vec<String>,
}

#[derive(Debug, Serialize)]
struct DomainInfo {
    lo: [f64; 4],
    hi: [f64; 4],
}

#[derive(Debug, Serialize)]
struct GpuInfo {
    takes: bool,
    nodes: usize,
    max_nodes: usize,
}

#[derive(Debug, Serialize)]
struct ParamInfo {
    name: String,
    default: f64,
    range: Option<[f64; 2]>,
    /// The surfaces whose field reads the param.
    fields: Vec<String>,
    /// Every part of the scene that depends on it, named as [`parts`] names them.
    reaches: Vec<String>,
}

#[derive(Debug, Serialize)]
struct CameraInfo {
    from: [f64; 4],
    to: [f64; 4],
    up: [f64; 4],
    over: [f64; 4],
    projection: ProjectionInfo,
    frame: FrameInfo,
}

#[derive(Debug, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum ProjectionInfo {
    Perspective { fov_degrees: f64 },
    Orthographic { height: f64 },
}

#[derive(Debug, Serialize)]
struct FrameInfo {
    right: [f64; 4],
    up: [f64; 4],
    over: [f64; 4],
    back: [f64; 4],
}

#[derive(Debug, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum LightInfo {
    Point {
        position: [f64; 4],
        color: [f64; 3],
    },
    Directional {
        direction: [f64; 4],
        color: [f64; 3],
    },
}

#[derive(Debug, Serialize)]
struct RenderInfo {
    width: u32,
    height: u32,
    tree_depth: u32,
    samples: u32,
    bisection: u32,
    roots: &'static str,
    silhouette: Option<[f64; 3]>,
    boundary: Option<[f64; 3]>,
    ambient: [f64; 3],
    background: [f64; 3],
    exposure: f64,
    view: &'static str,
    retina: u32,
    depth_cue: bool,
    /// Yaw and pitch, in degrees, as `--orbit` takes them.
    orbit_degrees: [f64; 2],
    opacity: f64,
}

/// Each part of the scene that params may drive, with the params it reads:
/// per surface (in scene order) its field `f`, `rotate` and `material`,
/// then the camera, each light (1-based), `ambient`, `background`, and
/// the volume view's `orbit` and `opacity`.
fn parts(scene: &Scene) -> Vec<(String, Vec<ParamId>)> {
    let looks = &scene.looks;
    let reads = |roots: &[NodeId]| looks.context.params_of(roots);
    let mut parts = Vec::new();
    for ((surface, rotation), m) in scene
        .surfaces
        .iter()
        .zip(&looks.rotations)
        .zip(&looks.materials)
    {
        let material = [
            &m.ambient[..],
            &m.diffuse,
            &m.specular,
            &[m.ka, m.kd, m.ks, m.shininess],
        ];
        let name = &surface.name;
        parts.push((format!("surface {name}: f"), surface.field.params()));
        parts.push((format!("surface {name}: rotate"), reads(rotation)));
        parts.push((
            format!("surface {name}: material"),
            reads(&material.concat()),
        ));
    }
    let camera = &looks.camera;
    let (ProjectionNodes::Perspective { fov: projection }
    | ProjectionNodes::Orthographic { height: projection }) = camera.projection;
    let vectors = [camera.from, camera.to, camera.up, camera.over];
    let mut nodes: Vec<NodeId> = vectors.iter().flat_map(|v| v.nodes).collect();
    nodes.push(projection);
    parts.push(("camera".to_string(), reads(&nodes)));
    for (i, light) in looks.lights.iter().enumerate() {
        let (LightNodes::Point {
            position: at,
            color,
        }
        | LightNodes::Directional {
            direction: at,
            color,
        }) = light;
        parts.push((
            format!("light {}", i + 1),
            reads(&[&at.nodes[..], color].concat()),
        ));
    }
    parts.push(("ambient".to_string(), reads(&looks.ambient)));
    parts.push(("background".to_string(), reads(&looks.background)));
    let volume = &looks.volume;
    parts.push(("orbit".to_string(), reads(&[volume.yaw, volume.pitch])));
    parts.push(("opacity".to_string(), reads(&[volume.opacity])));
    parts
}

impl Info {
    fn of(scene: &Scene, path: String) -> Info {
        let param_name = |id: &ParamId| scene.params[id.index()].name.clone();
        let surfaces = scene
            .surfaces
            .iter()
            .map(|surface| {
                let (_, _, sizes) = with_gradient(&surface.field);
                SurfaceInfo {
                    name: surface.name.clone(),
                    f_nodes: sizes.f,
                    f_and_gradient_nodes: sizes.f_and_gradient,
                    domain: DomainInfo {
                        lo: surface.domain.lo.to_array(),
                        hi: surface.domain.hi.to_array(),
                    },
                    params: surface.field.params().iter().map(param_name).collect(),
                }
            })
            .collect();
        let nodes = shader_nodes(scene);
        let parts = parts(scene);
        let params = scene
            .params
            .iter()
            .enumerate()
            .map(|(i, param)| {
                let id = ParamId(i as u32);
                let reaches: Vec<String> = parts
                    .iter()
                    .filter(|(_, reads)| reads.contains(&id))
                    .map(|(part, _)| part.clone())
                    .collect();
                let fields = scene
                    .surfaces
                    .iter()
                    .filter(|s| s.field.params().contains(&id))
                    .map(|s| s.name.clone())
                    .collect();
                ParamInfo {
                    name: param.name.clone(),
                    default: param.default,
                    range: param.range.map(|(lo, hi)| [lo, hi]),
                    fields,
                    reaches,
                }
            })
            .collect();
        let look = scene.default_look();
        let camera = look.camera;
        let frame = Frame::new(&camera);
        let render = scene.render;
        Info {
            scene: path,
            surfaces,
            gpu: GpuInfo {
                takes: nodes <= MAX_SHADER_NODES,
                nodes,
                max_nodes: MAX_SHADER_NODES,
            },
            params,
            camera: CameraInfo {
                from: camera.from.to_array(),
                to: camera.to.to_array(),
                up: camera.up.to_array(),
                over: camera.over.to_array(),
                projection: match camera.projection {
                    Projection::Perspective { fov } => ProjectionInfo::Perspective {
                        fov_degrees: fov.to_degrees(),
                    },
                    Projection::Orthographic { height } => ProjectionInfo::Orthographic { height },
                },
                frame: FrameInfo {
                    right: frame.right.to_array(),
                    up: frame.up.to_array(),
                    over: frame.over.to_array(),
                    back: frame.back.to_array(),
                },
            },
            lights: look
                .lights
                .iter()
                .map(|light| match *light {
                    Light::Point { position, color } => LightInfo::Point {
                        position: position.to_array(),
                        color: color.to_array(),
                    },
                    Light::Directional { direction, color } => LightInfo::Directional {
                        direction: direction.to_array(),
                        color: color.to_array(),
                    },
                })
                .collect(),
            render: RenderInfo {
                width: render.width,
                height: render.height,
                tree_depth: render.tree_depth,
                samples: render.samples,
                bisection: render.bisection,
                roots: render.roots.word(),
                silhouette: render.silhouette.map(|c| c.to_array()),
                boundary: render.boundary.map(|c| c.to_array()),
                ambient: look.ambient.to_array(),
                background: look.background.to_array(),
                exposure: render.exposure,
                view: render.view.word(),
                retina: render.retina,
                depth_cue: render.depth_cue,
                orbit_degrees: [look.volume.yaw.to_degrees(), look.volume.pitch.to_degrees()],
                opacity: look.volume.opacity,
            },
        }
    }

    /// The report for people: one section per kind of thing, aligned.
    fn text(&self) -> String {
        let mut out = format!("scene {}\n", self.scene);
        for s in &self.surfaces {
            out += &format!("\nsurface {}\n", s.name);
            table(
                &mut out,
                vec![
                    vec!["F".into(), format!("{} nodes", s.f_nodes)],
                    vec![
                        "F and gradient".into(),
                        format!("{} nodes", s.f_and_gradient_nodes),
                    ],
                    vec![
                        "domain".into(),
                        format!("{} to {}", vector(&s.domain.lo), vector(&s.domain.hi)),
                    ],
                    vec!["params".into(), list(&s.params, "none")],
                ],
            );
        }
        let gpu = &self.gpu;
        out += &if gpu.takes {
            format!(
                "\nGPU backend: takes the scene (its fields and their gradients have {} nodes, \
                 at most {})\n",
                gpu.nodes, gpu.max_nodes
            )
        } else {
            format!(
                "\nGPU backend: does not take the scene: its fields and their gradients have {} \
                 nodes, more than it compiles ({}); only the CPU backend renders it\n",
                gpu.nodes, gpu.max_nodes
            )
        };
        out += "\nparams\n";
        if self.params.is_empty() {
            out += "  none\n";
        }
        let rows = self.params.iter().map(|p| {
            let range = p.range.map_or("none".into(), |[lo, hi]| {
                format!("[{}, {}]", number(lo), number(hi))
            });
            vec![
                p.name.clone(),
                format!("default {}", number(p.default)),
                format!("range {range}"),
                format!("reaches {}", list(&p.reaches, "nothing")),
            ]
        });
        table(&mut out, rows.collect());
        let c = &self.camera;
        out += "\ncamera (at the params' defaults)\n";
        let projection = match c.projection {
            ProjectionInfo::Perspective { fov_degrees } => {
                format!("perspective, fov {}deg", number(fov_degrees))
            }
            ProjectionInfo::Orthographic { height } => {
                format!("orthographic, height {}", number(height))
            }
        };
        let f = &c.frame;
        let rows = [
            ("from", &c.from),
            ("to", &c.to),
            ("up", &c.up),
            ("over", &c.over),
        ];
        let mut rows: Vec<Vec<String>> = rows
            .iter()
            .map(|(k, v)| vec![k.to_string(), vector(v)])
            .collect();
        rows.push(vec!["projection".into(), projection]);
        let frame = [
            ("frame right", &f.right),
            ("      up'", &f.up),
            ("      over'", &f.over),
            ("      back", &f.back),
        ];
        rows.extend(frame.iter().map(|(k, v)| vec![k.to_string(), unit(v)]));
        table(&mut out, rows);
        out += "\nlights (at the params' defaults)\n";
        if self.lights.is_empty() {
            out += "  none\n";
        }
        let rows = self.lights.iter().enumerate().map(|(i, light)| {
            let (kind, key, at, color) = match light {
                LightInfo::Point { position, color } => ("point", "position", position, color),
                LightInfo::Directional { direction, color } => {
                    ("directional", "direction", direction, color)
                }
            };
            let at = format!("{key} {}", vector(at));
            vec![format!("light {}", i + 1), kind.into(), at, rgb(color)]
        });
        table(&mut out, rows.collect());
        out += "\nrender\n";
        let rows = settings::RENDER
            .iter()
            .map(|s| vec![s.name.to_string(), self.render.text(s.name)]);
        table(&mut out, rows.collect());
        out
    }
}

impl RenderInfo {
    /// The render setting `name` as a scene would write it.
    fn text(&self, name: &str) -> String {
        let off = |c: &Option<[f64; 3]>| c.as_ref().map_or("off".into(), rgb);
        match name {
            "width" => self.width.to_string(),
            "height" => self.height.to_string(),
            "tree_depth" => self.tree_depth.to_string(),
            "samples" => self.samples.to_string(),
            "bisection" => self.bisection.to_string(),
            "roots" => self.roots.into(),
            "silhouette" => off(&self.silhouette),
            "boundary" => off(&self.boundary),
            "ambient" => rgb(&self.ambient),
            "background" => rgb(&self.background),
            "exposure" => number(self.exposure),
            "view" => self.view.into(),
            "retina" => self.retina.to_string(),
            "depth_cue" => if self.depth_cue { "on" } else { "off" }.into(),
            "orbit" => format!(
                "({}deg, {}deg)",
                number(self.orbit_degrees[0]),
                number(self.orbit_degrees[1])
            ),
            "opacity" => number(self.opacity),
            other => unreachable!("imp4 info does not show the render setting `{other}`"),
        }
    }
}

/// Appends `rows`, indented, each column but the last padded to its widest entry.
fn table(out: &mut String, rows: Vec<Vec<String>>) {
    let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            rows.iter()
                .filter_map(|row| row.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(cell, width)| format!("{cell:<width$}"))
            .collect();
        *out += format!("  {}", cells.join("  ")).trim_end();
        out.push('\n');
    }
}

/// A number for people: ten significant digits, without a negative zero,
/// in exponent form when very small or large.
fn number(x: f64) -> String {
    let rounded: f64 = format!("{x:.9e}").parse().unwrap_or(x);
    if rounded == 0.0 {
        "0".to_string()
    } else if !(1e-6..1e15).contains(&rounded.abs()) {
        format!("{rounded:e}")
    } else {
        rounded.to_string()
    }
}

/// A frame vector for people: it has unit length, so components below
/// 1e-12 are rounding and show as 0.
fn unit(v: &[f64; 4]) -> String {
    vector(&v.map(|x| if x.abs() < 1e-12 { 0.0 } else { x }))
}

fn vector(v: &[f64; 4]) -> String {
    let [x, y, z, w] = v.map(number);
    format!("({x}, {y}, {z}, {w})")
}

fn rgb(c: &[f64; 3]) -> String {
    let [r, g, b] = c.map(number);
    format!("rgb({r}, {g}, {b})")
}

fn list(items: &[String], empty: &str) -> String {
    if items.is_empty() {
        empty.to_string()
    } else {
        items.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::check_source;

    /// The JSON's render keys are the settings table's, the orbit's in
    /// degrees, and the text shows every one: a new setting fails here
    /// until `imp4 info` reports it.
    #[test]
    fn the_render_section_has_every_setting_of_the_table() {
        let checked = check_source(
            "scene.imp4",
            "surface s { f(p) = length(p) - 1; domain = box(-2, 2); }\n\
             camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }\n\
             light directional { direction = (0, 0, 0, -1); }\n",
        );
        let scene = checked.scene.expect("a scene");
        let info = Info::of(&scene, "scene.imp4".into());
        let json = serde_json::to_value(&info.render).unwrap();
        let mut keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut names: Vec<&str> = settings::RENDER
            .iter()
            .map(|s| {
                if s.name == "orbit" {
                    "orbit_degrees"
                } else {
                    s.name
                }
            })
            .collect();
        keys.sort_unstable();
        names.sort_unstable();
        assert_eq!(keys, names);
        for setting in settings::RENDER {
            assert!(
                !info.render.text(setting.name).is_empty(),
                "{}",
                setting.name
            );
        }
    }
}
