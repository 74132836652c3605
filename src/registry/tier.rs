//! Quality tiers: which of a kind's settings a render uses.

use serde::{Deserialize, Serialize};

/// Quality tiers: the speed/accuracy trade (DESIGN.md §8).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Tier {
    Draft,
    Preview,
    #[default]
    Final,
    Reference,
}

impl Tier {
    pub const ALL: [Tier; 4] = [Tier::Draft, Tier::Preview, Tier::Final, Tier::Reference];
    pub fn name(self) -> &'static str {
        match self {
            Tier::Draft => "draft",
            Tier::Preview => "preview",
            Tier::Final => "final",
            Tier::Reference => "reference",
        }
    }
}

/// A tier name that is none of [`Tier::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown quality tier `{name}`; use draft, preview, final or reference")]
pub struct TierError {
    pub name: String,
}

impl std::str::FromStr for Tier {
    type Err = TierError;
    fn from_str(s: &str) -> Result<Self, TierError> {
        Tier::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| TierError {
                name: s.to_string(),
            })
    }
}

impl std::fmt::Display for Tier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
