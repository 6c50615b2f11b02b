//! The stable text form of the IR (`imp4c --emit ir`).
//!
//! Only the nodes a field depends on are printed, renumbered `%0, %1, ...`
//! in arena (topological) order, so the output depends on nothing but the
//! scene's meaning and the order it was written in.

use std::fmt::Write;

use glam::{DMat4, DVec3};

use super::{
    infix, CameraNodes, Context, Field, LightNodes, Looks, MaterialNodes, Node, NodeId, Param,
    ProjectionNodes, RenderSettings, Scene, Surface, Vec4Nodes, ViewMode,
};

pub fn print_scene(scene: &Scene) -> String {
    let mut out = String::new();
    for param in &scene.params {
        let _ = write!(out, "param {} = {}", param.name, param.default);
        if let Some((lo, hi)) = param.range {
            let _ = write!(out, " in [{lo}, {hi}]");
        }
        out.push('\n');
    }
    let looks = Numbers {
        looks: &scene.looks,
        param_names: scene.params.iter().map(|p| p.name.clone()).collect(),
    };
    for (index, surface) in scene.surfaces.iter().enumerate() {
        print_surface(&mut out, surface, index, &looks, &scene.params);
    }
    print_camera(&mut out, &scene.looks.camera, &looks);
    for light in &scene.looks.lights {
        let (kind, key, vector, color) = match light {
            LightNodes::Point { position, color } => ("point", "position", position, color),
            LightNodes::Directional { direction, color } => {
                ("directional", "direction", direction, color)
            }
        };
        let _ = writeln!(
            out,
            "light {kind} {key}={} color={}",
            looks.vec4(vector),
            looks.rgb(color)
        );
    }
    print_render(&mut out, &scene.render, &looks);
    out
}

/// Writes the look's numbers: a constant as itself, a param-driven
/// number as its expression in parentheses.
struct Numbers<'a> {
    looks: &'a Looks,
    param_names: Vec<String>,
}

impl Numbers<'_> {
    fn context(&self) -> &Context {
        &self.looks.context
    }

    fn number(&self, id: NodeId) -> String {
        match self.context().const_value(id) {
            Some(x) => format!("{x}"),
            None => format!("({})", infix(self.context(), id, &self.param_names)),
        }
    }

    fn vec4(&self, v: &Vec4Nodes) -> String {
        let [x, y, z, w] = v.nodes.map(|id| self.number(id));
        format!("({x}, {y}, {z}, {w})")
    }

    fn rgb(&self, c: &[NodeId; 3]) -> String {
        let [r, g, b] = c.map(|id| self.number(id));
        format!("rgb({r}, {g}, {b})")
    }

    /// Row by row, so the matrix reads as it acts on column vectors.
    fn matrix(&self, m: &[NodeId; 16]) -> String {
        let rows: Vec<String> = (0..4)
            .map(|r| {
                let [a, b, c, d] = [0, 1, 2, 3].map(|c| self.number(m[4 * c + r]));
                format!("({a}, {b}, {c}, {d})")
            })
            .collect();
        format!("[{}]", rows.join(", "))
    }

    fn is_identity(&self, m: &[NodeId; 16]) -> bool {
        let identity = DMat4::IDENTITY.to_cols_array();
        m.iter()
            .zip(identity)
            .all(|(&id, x)| self.context().const_value(id) == Some(x))
    }

    fn material(&self, m: &MaterialNodes) -> String {
        format!(
            "ambient={} diffuse={} specular={} ka={} kd={} ks={} shininess={}",
            self.rgb(&m.ambient),
            self.rgb(&m.diffuse),
            self.rgb(&m.specular),
            self.number(m.ka),
            self.number(m.kd),
            self.number(m.ks),
            self.number(m.shininess)
        )
    }
}

fn print_surface(
    out: &mut String,
    surface: &Surface,
    index: usize,
    looks: &Numbers,
    params: &[Param],
) {
    let _ = writeln!(out, "surface {}", surface.name);
    let d = surface.domain;
    let _ = writeln!(
        out,
        "  domain [{}, {}] x [{}, {}] x [{}, {}] x [{}, {}]",
        d.lo.x, d.hi.x, d.lo.y, d.hi.y, d.lo.z, d.hi.z, d.lo.w, d.hi.w
    );
    let rotate = &looks.looks.rotations[index];
    if !looks.is_identity(rotate) {
        let _ = writeln!(out, "  rotate {}", looks.matrix(rotate));
    }
    let material = looks.material(&looks.looks.materials[index]);
    let _ = writeln!(out, "  material {material}");
    print_field(out, &surface.field, params);
}

/// Prints `field` as one line per node, `%k = ...`, then its root.
pub fn print_field(out: &mut String, field: &Field, params: &[Param]) {
    let live = field.context.reachable(field.root);
    let mut number = vec![usize::MAX; field.root.index() + 1];
    for (k, id) in live.iter().enumerate() {
        number[id.index()] = k;
    }
    let _ = writeln!(out, "  field ({} nodes)", live.len());
    for (k, &id) in live.iter().enumerate() {
        let name = |id: super::NodeId| format!("%{}", number[id.index()]);
        let text = match field.context.node(id) {
            Node::Const(bits) => format!("{}", f64::from_bits(bits)),
            Node::Var(axis) => axis.name().to_string(),
            Node::Param(p) => format!("param {}", params[p.index()].name),
            Node::Unary(op, a) => format!("{} {}", op.name(), name(a)),
            Node::Binary(op, a, b) => match op.symbol() {
                Some(symbol) => format!("{} {symbol} {}", name(a), name(b)),
                None => format!("{} {}, {}", op.name(), name(a), name(b)),
            },
            Node::PowI(a, n) => format!("{} ^ {n}", name(a)),
        };
        let _ = writeln!(out, "    %{k} = {text}");
    }
    let _ = writeln!(out, "  root %{}", number[field.root.index()]);
}

fn print_camera(out: &mut String, camera: &CameraNodes, looks: &Numbers) {
    let projection = match camera.projection {
        ProjectionNodes::Perspective { fov } => format!("perspective fov={}", looks.number(fov)),
        ProjectionNodes::Orthographic { height } => {
            format!("orthographic height={}", looks.number(height))
        }
    };
    let _ = writeln!(
        out,
        "camera {projection} from={} to={} up={} over={}",
        looks.vec4(&camera.from),
        looks.vec4(&camera.to),
        looks.vec4(&camera.up),
        looks.vec4(&camera.over)
    );
}

fn print_render(out: &mut String, r: &RenderSettings, looks: &Numbers) {
    let highlight = |c: Option<DVec3>| {
        c.map_or("off".to_string(), |c| {
            format!("rgb({}, {}, {})", c.x, c.y, c.z)
        })
    };
    let _ = writeln!(
        out,
        "render width={} height={} ambient={} background={} tree_depth={} samples={} bisection={} roots={} silhouette={} boundary={}",
        r.width,
        r.height,
        looks.rgb(&looks.looks.ambient),
        looks.rgb(&looks.looks.background),
        r.tree_depth,
        r.samples,
        r.bisection,
        r.roots.word(),
        highlight(r.silhouette),
        highlight(r.boundary)
    );
    if r.view == ViewMode::Volume {
        let volume = &looks.looks.volume;
        let _ = writeln!(
            out,
            "volume retina={} depth_cue={} yaw={} pitch={} opacity={}",
            r.retina,
            r.depth_cue,
            looks.number(volume.yaw),
            looks.number(volume.pitch),
            looks.number(volume.opacity)
        );
    }
}
