//! The integration tests, as one binary: each file is a module, so wgpu and egui are linked
//! once instead of once per file (see docs/design-notes.md, "One test binary").

mod common;

mod bad_inputs;
mod bench;
mod ci;
mod cli;
mod compiler;
mod controls;
mod editor;
mod editor_groups;
mod editor_ux;
mod editor_viewer;
mod editor_window;
mod fuzz;
mod golden;
mod gpu_errors;
mod graph_edit;
mod graph_files;
mod groups;
mod kinds;
mod layering;
mod material;
mod oil_charcoal;
mod pass_cache;
mod passes_export;
mod prepare;
mod presets;
mod registry;
mod reload;
mod scene;
mod stability;
mod substrate;
mod watercolor;
