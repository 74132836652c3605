//! The names of the scene shader's material features (its naga_oil `#ifdef`s): the registry
//! validates the scene shader with all of them, a scene runs the variant of those it uses.
//!
//! ```
//! use atelier::registry::SceneFeatures;
//! let plain = SceneFeatures::default();
//! assert_eq!(plain.key(), "plain");
//! assert_eq!(SceneFeatures::all().defs().len(), 7);
//! ```

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct SceneFeatures {
    /// Some object has a highlight (Blinn or Ward).
    pub specular: bool,
    /// Some object uses Ward's anisotropic highlight.
    pub ward: bool,
    pub normal_maps: bool,
    pub specular_maps: bool,
    /// Some material cuts its surface by alpha (glTF MASK or BLEND).
    pub alpha: bool,
    /// Some material adds procedural noise to a control channel.
    pub noise: bool,
    pub proxies: bool,
}

impl SceneFeatures {
    /// Every feature: the variant the registry validates.
    pub fn all() -> Self {
        SceneFeatures {
            specular: true,
            ward: true,
            normal_maps: true,
            specular_maps: true,
            alpha: true,
            noise: true,
            proxies: true,
        }
    }

    /// The shader defs of this variant.
    pub fn defs(&self) -> Vec<&'static str> {
        let mut d = Vec::new();
        for (on, name) in [
            (self.specular, "SPECULAR"),
            (self.ward, "WARD"),
            (self.normal_maps, "NORMAL_MAP"),
            (self.specular_maps, "SPECULAR_MAP"),
            (self.alpha, "ALPHA"),
            (self.noise, "NOISE"),
            (self.proxies, "PROXY"),
        ] {
            if on {
                d.push(name);
            }
        }
        d
    }

    /// A readable key: the features used, joined by `+`, or `plain`.
    pub fn key(&self) -> String {
        let d = self.defs();
        if d.is_empty() {
            "plain".to_string()
        } else {
            d.iter()
                .map(|s| s.to_ascii_lowercase())
                .collect::<Vec<_>>()
                .join("+")
        }
    }
}
