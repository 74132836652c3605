//! Socket types and the texture formats they map to (DESIGN.md §3).

use serde::{Deserialize, Serialize};

/// What flows along a link. Links between different types are refused, never converted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum SocketType {
    /// Linear RGB colour with alpha.
    Color,
    /// Linear eye depth; always 32-bit float, never f16 (precision far from the camera).
    Depth,
    /// Signed art-direction control map (thesis Table 6.1), nominally in [-1, 1].
    Control,
    /// Single-channel scalar field (edges, masks).
    Mask,
    /// Vectors such as normals or flow directions, signed.
    Vector,
    /// Structure tensors and other data that needs full precision.
    Tensor,
    /// Paper or canvas: U inclination, V inclination, height.
    Substrate,
    /// Edge data of the watercolor filters (MNPR's edgeTarget): r edge magnitude, g
    /// edge-darkening gradient, b gaps & overlaps gradient, a bleeding mask.
    Edges,
}

impl SocketType {
    pub const ALL: [SocketType; 8] = [
        SocketType::Color,
        SocketType::Depth,
        SocketType::Control,
        SocketType::Mask,
        SocketType::Vector,
        SocketType::Tensor,
        SocketType::Substrate,
        SocketType::Edges,
    ];

    /// The format a target of this type gets at a given precision.
    pub fn format(self, precision: Precision) -> TargetFormat {
        use TargetFormat::*;
        match (self, precision) {
            (SocketType::Depth, _) => R32Float,
            (SocketType::Mask, Precision::Half) => R16Float,
            (SocketType::Mask, Precision::Full) => R32Float,
            (SocketType::Tensor, Precision::Full) | (SocketType::Tensor, Precision::Default) => {
                Rgba32Float
            }
            (SocketType::Mask, Precision::Default) => R16Float,
            (_, Precision::Full) => Rgba32Float,
            _ => Rgba16Float,
        }
    }

    /// Number of channels a shader has to write for this type.
    pub fn channels(self) -> u32 {
        match self {
            SocketType::Depth | SocketType::Mask => 1,
            _ => 4,
        }
    }
}

/// Precision override of a target (per quality tier).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Precision {
    /// The socket type's own format.
    #[default]
    Default,
    /// 16-bit float.
    Half,
    /// 32-bit float.
    Full,
}

/// Texture formats the compiler plans with. Mirrors the wgpu formats without depending on wgpu.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum TargetFormat {
    Rgba16Float,
    Rgba32Float,
    R16Float,
    R32Float,
    /// Hardware depth buffer of geometry passes.
    Depth32Float,
}

impl TargetFormat {
    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            TargetFormat::Rgba16Float => 8,
            TargetFormat::Rgba32Float => 16,
            TargetFormat::R16Float => 2,
            TargetFormat::R32Float | TargetFormat::Depth32Float => 4,
        }
    }

    pub fn channels(self) -> u32 {
        match self {
            TargetFormat::Rgba16Float | TargetFormat::Rgba32Float => 4,
            _ => 1,
        }
    }

    /// Whether a linear sampler may read it without optional device features.
    pub fn filterable(self) -> bool {
        matches!(self, TargetFormat::Rgba16Float | TargetFormat::R16Float)
    }
}
