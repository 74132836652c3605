//! A/B compare in the viewer: the viewed target (A, left of the wipe line) against a second
//! picture (B, right of it); the user drags the line. B is either another target of the graph, rendered live with
//! every change, or a snapshot pinned from the viewer (a copy of its picture at that moment,
//! so a change can be judged against what was there before).

use super::state::{EditorApp, LogLevel};
use super::viewer::{Display, ViewSettings};
use crate::graph::SocketRef;
use crate::registry::TargetFormat;

/// What A is compared with.
#[derive(Debug, Clone, PartialEq)]
pub enum Against {
    /// A copy of the viewer's picture as it was when pinned; `what` says what it showed.
    Snapshot { what: String },
    /// Another target, rendered with A.
    Target(SocketRef),
}

pub struct Compare {
    pub against: Against,
    /// B's picture (for a target: drawn with each render).
    pub display: Option<Display>,
    /// A snapshot's copy of the target, its format and how it was viewed (the zoomed viewer
    /// draws from it).
    pub snapshot: Option<(wgpu::Texture, TargetFormat, ViewSettings)>,
    /// Where the wipe line is across the picture, 0 (left edge) to 1 (right edge); A shows
    /// left of it, B right of it.
    pub split: f32,
}

impl Compare {
    /// The target B shows when it is rendered live.
    pub fn live_target(&self) -> Option<SocketRef> {
        match &self.against {
            Against::Target(r) => Some(r.clone()),
            Against::Snapshot { .. } => None,
        }
    }

    /// B's name in the viewer.
    pub fn label(&self) -> String {
        match &self.against {
            Against::Snapshot { what } => format!("snapshot of {what}"),
            Against::Target(r) => r.to_string(),
        }
    }
}

impl EditorApp {
    /// Pins what the viewer shows now as B: a copy of the viewed target, shown as it is
    /// viewed now.
    pub fn pin_snapshot(&mut self) {
        let what = self
            .shown()
            .map(|r| r.to_string())
            .unwrap_or_else(|| "the output".to_string());
        let Some((source, format)) = self.shown().and_then(|r| self.target_texture(&r)) else {
            self.log(LogLevel::Warning, "nothing to pin yet".to_string());
            return;
        };
        let device = self.renderer.ctx.device.clone();
        let size = source.size();
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("editor pinned snapshot"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: source.format(),
            usage: wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_texture(source.as_image_copy(), texture.as_image_copy(), size);
        let view = self.preview.view;
        let mut display = None;
        self.preview.draw_display(
            &device,
            &mut encoder,
            &texture.create_view(&Default::default()),
            format,
            &mut display,
            &view,
        );
        self.renderer.ctx.queue.submit([encoder.finish()]);
        self.set_compare(Some(Compare {
            against: Against::Snapshot { what },
            display,
            snapshot: Some((texture, format, view)),
            split: 0.5,
        }));
    }

    /// Compares the viewed target with `target`, rendered live from now on.
    pub fn compare_with(&mut self, target: SocketRef) {
        self.set_compare(Some(Compare {
            against: Against::Target(target),
            display: None,
            snapshot: None,
            split: 0.5,
        }));
        self.changed();
    }

    /// Replaces (None: ends) the comparison, freeing B's picture.
    pub fn set_compare(&mut self, compare: Option<Compare>) {
        self.preview.display_generation += 1;
        if let Some(old) = std::mem::replace(&mut self.preview.compare, compare)
            && let Some(d) = old.display
        {
            self.preview.free_display(&d);
        }
    }

    /// The comparison the viewer shows, if any.
    pub fn compare(&self) -> Option<&Compare> {
        self.preview.compare.as_ref()
    }

    /// Moves the wipe line (0: all B … 1: all A).
    pub fn set_split(&mut self, split: f32) {
        if let Some(c) = &mut self.preview.compare {
            c.split = if split.is_finite() {
                split.clamp(0.0, 1.0)
            } else {
                0.5
            };
        }
    }
}
