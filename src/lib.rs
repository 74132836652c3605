//! Atelier: a node-based stylization graph renderer.
//!
//! The data flow is `graph` (the document) + `registry` (node kinds) → `compile` (a pure
//! [`compile::Plan`]) → `gpu` (executes the plan with wgpu) → images. The CLI and, later, the
//! editor are thin front ends over [`project::Project`] and [`render::Renderer`].
//!
//! ```no_run
//! use atelier::{project::Project, render::{Renderer, RenderRequest}};
//! let project = Project::open(".").map_err(anyhow::Error::msg)?;
//! let graph = project.load_graph("graphs/framework.ron")?;
//! let mut renderer = Renderer::new_headless()?;
//! let request = RenderRequest { width: 640, height: 360, ..Default::default() };
//! let rendered = renderer.render(&project, &graph, &request)?;
//! atelier::image_io::write_image("out.png", &rendered.image, rendered.socket_type)?;
//! # Ok::<(), anyhow::Error>(())
//! ```

pub mod bench;
pub mod ci;
pub mod cli;
pub mod compare;
pub mod compile;
pub mod editor;
pub mod files;
pub mod gpu;
pub mod graph;
pub mod image_io;
pub mod look;
pub mod preset;
pub mod project;
pub mod registry;
pub mod reload;
pub mod render;
pub mod scene;
pub mod sequence;
pub mod substrate;

/// The README's library example, compiled as a doc test so it stays true.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
