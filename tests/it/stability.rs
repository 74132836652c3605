//! Parameter-extreme sweep: every node kind in `nodes/` (new kinds are covered without
//! touching this file) rendered with each parameter at its range minimum, maximum, zero and
//! default, and with extreme inputs (all black, all white, depth at near and far, control maps
//! at ±1 and ±4). No target may hold NaN or Inf.

use crate::common;

use atelier::compile::{Request, compile};
use atelier::graph::{Graph, Node, ParamValue, SocketRef};
use atelier::project::LoadedGraph;
use atelier::registry::{Builtin, Descriptor, ParamType, SocketType};
use atelier::render::{RenderRequest, Renderer};

const SIZE: u32 = 16;

/// An extreme input: its name and the value it gives each socket type.
type InputConfig = (&'static str, fn(SocketType) -> [f64; 4]);

fn input_configs() -> Vec<InputConfig> {
    vec![
        ("black", |_| [0.0; 4]),
        ("white", |_| [1.0; 4]),
        ("depth near", |t| {
            if t == SocketType::Depth {
                [1e-4; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("depth far", |t| {
            if t == SocketType::Depth {
                [1e6; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control +1", |t| {
            if t == SocketType::Control {
                [1.0; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control -1", |t| {
            if t == SocketType::Control {
                [-1.0; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control +4", |t| {
            if t == SocketType::Control {
                [4.0; 4]
            } else {
                [0.5; 4]
            }
        }),
        ("control -4", |t| {
            if t == SocketType::Control {
                [-4.0; 4]
            } else {
                [0.5; 4]
            }
        }),
    ]
}

/// Parameter settings: all defaults, then each parameter alone at its extremes.
fn param_settings(desc: &Descriptor) -> Vec<(String, Option<(String, ParamValue)>)> {
    let mut out = vec![("defaults".to_string(), None)];
    for p in &desc.params {
        let values: Vec<ParamValue> = match p.ty {
            ParamType::Text => continue,
            ParamType::Bool => vec![ParamValue::Bool(false), ParamValue::Bool(true)],
            ParamType::Enum => (0..p.options.len())
                .map(|i| ParamValue::Number(i as f64))
                .collect(),
            ParamType::Color => [0.0, 1.0, -4.0, 4.0]
                .iter()
                .map(|v| ParamValue::Vector(vec![*v; 4]))
                .collect(),
            ParamType::Vec2 => [0.0, 1.0, -1e6, 1e6]
                .iter()
                .map(|v| ParamValue::Vector(vec![*v; 2]))
                .collect(),
            ParamType::Float | ParamType::Int => {
                let d = p.default.as_f64().unwrap_or(0.0);
                let mut v = match p.range {
                    Some((lo, hi)) => vec![lo, hi, 0.0, d],
                    None => vec![-1e6, 1e6, 0.0, d],
                };
                v.dedup();
                v.into_iter().map(ParamValue::Number).collect()
            }
        };
        for v in values {
            out.push((format!("{} = {v}", p.name), Some((p.name.clone(), v))));
        }
    }
    out
}

#[test]
fn every_kind_stays_finite_at_the_extremes() {
    let project = common::project();
    let mut renderer = Renderer::new_headless().unwrap();
    let mut renders = 0;
    let mut kinds = 0;
    for (name, kind) in &project.registry.kinds {
        let desc = &kind.desc;
        if matches!(desc.builtin, Some(Builtin::Output | Builtin::Image)) {
            continue; // no pass of their own (image is covered by the bad-input corpus)
        }
        kinds += 1;
        let configs = if desc.inputs.is_empty() {
            input_configs()[..1].to_vec()
        } else {
            input_configs()
        };
        for (config, value_of) in &configs {
            for (setting, param) in param_settings(desc) {
                let mut g = Graph::new("sweep");
                g.scene = "../assets/scenes/still_life.gltf".to_string();
                let mut node = Node::new(name.clone());
                if let Some((p, v)) = &param {
                    node.params.insert(p.clone(), v.clone());
                }
                g.nodes.insert("k".into(), node);
                for input in &desc.inputs {
                    let id = format!("in_{}", input.name);
                    let mut c = Node::new("constant");
                    c.params.insert(
                        "value".into(),
                        ParamValue::Vector(value_of(input.ty).to_vec()),
                    );
                    g.nodes.insert(id.clone(), c);
                    let out = match input.ty {
                        SocketType::Color => "color",
                        SocketType::Depth => "depth",
                        SocketType::Control => "control",
                        SocketType::Mask => "mask",
                        SocketType::Vector => "vector",
                        SocketType::Tensor => "tensor",
                        SocketType::Substrate => "substrate",
                        SocketType::Edges => "edges",
                    };
                    g.connect(
                        SocketRef::new(id, out),
                        SocketRef::new("k", input.name.clone()),
                    );
                }
                let request = Request {
                    outputs: desc
                        .outputs
                        .iter()
                        .map(|o| SocketRef::new("k", o.name.clone()))
                        .collect(),
                    width: SIZE,
                    height: SIZE,
                    ..Request::default()
                };
                let what = format!("kind `{name}`, inputs {config}, {setting}");
                let plan = compile(&g, &project.registry, &request)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                let loaded = LoadedGraph {
                    graph: g,
                    path: common::root().join("graphs/sweep.ron"),
                };
                let render_request = RenderRequest {
                    width: SIZE,
                    height: SIZE,
                    ..Default::default()
                };
                renderer
                    .execute(&project, &loaded, &render_request, &plan)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                for out in &plan.outputs {
                    let img = renderer.read_resource(&plan, out.resource).unwrap();
                    let bad = img.non_finite_count();
                    assert_eq!(bad, 0, "{what}: {} has {bad} NaN/Inf values", out.socket);
                }
                renders += 1;
            }
        }
    }
    assert!(kinds >= 5, "the sweep covered {kinds} kinds");
    eprintln!("stability sweep: {renders} renders over {kinds} kinds");
}
