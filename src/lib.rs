//! Atelier: a node-based stylization graph renderer.
//!
//! The data flow is `graph` (the document) + `registry` (node kinds) → `compile` (a pure
//! [`compile::Plan`]) → `gpu` (prepares the plan, then records it with wgpu) → images. The CLI
//! and the editor are thin front ends over [`project::Project`] and [`render::Renderer`].
//!
//! What a library user needs: [`project`] (open a project, load graphs), [`render`] (render a
//! graph or any target of it), [`graph`] (edit documents), [`registry`] (node kinds and their
//! values), [`compile`] (the plan, for inspection), [`image_io`] and [`compare`] (write and
//! compare images). The runtime's internals (pipeline cache, texture pool, prepared passes, the
//! scene's GPU state) are crate-private; the modules are layered as `tests/it/layering.rs`
//! checks (docs/design-notes.md, "Layers").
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

pub(crate) mod bench;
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
pub(crate) mod sequence;
pub mod substrate;

/// The README's library example, compiled as a doc test so it stays true.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
