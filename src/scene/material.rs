//! The painterly material of thesis chapter 4: its parameters, read from a glTF material's
//! `extras` (keys documented in `docs/material.md`), with defaults derived from the plain
//! glTF PBR material so that any file renders sensibly.

use serde_json::Value;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecularModel {
    None,
    /// Blinn isotropic.
    Blinn,
    /// Ward anisotropic.
    Ward,
}

/// Parameters of eqs. 4.1–4.8 and the specular models (thesis 4.1, MNPR's uber material).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Painterly {
    /// d_f, eq. 4.1: 0 flat, 1 fully diffuse.
    pub diffuse_factor: f32,
    /// C_s, eqs. 4.2 and 4.4.
    pub shade_color: [f32; 3],
    /// Eq. 4.2 (shade colour override) instead of eqs. 4.3–4.4.
    pub shade_override: bool,
    /// s_w, eq. 4.3.
    pub shade_wrap: f32,
    /// c, eq. 4.7.
    pub cangiante: f32,
    /// c_w, eq. 4.5.
    pub cangiante_wrap: f32,
    /// d, eq. 4.8.
    pub dilute: f32,
    /// d_w, eq. 4.6.
    pub dilute_wrap: f32,
    /// C_p, eq. 4.8 (the paper colour the lit side dilutes towards).
    pub paper_color: [f32; 3],
    pub specular_model: SpecularModel,
    /// Size of the highlight (Blinn), 0..1.
    pub specular_roll_off: f32,
    /// Ward roll-off along the tangent and the bitangent.
    pub roll_off_u: f32,
    pub roll_off_v: f32,
    /// Transition of the highlight: 0 a hard edge, 1 the model's own falloff.
    pub specular_diffusion: f32,
    /// 0 full highlight, 1 none.
    pub specular_transparency: f32,
    /// Per control channel (`CHANNELS` order).
    pub noise: [ChannelNoise; 12],
    /// Strength of the normal map's inclinations (MNPR's Bump_Depth, UI range [−5, 5]).
    pub bump_depth: f32,
    /// glTF texture index of a specular weight map (its red channel scales the highlight).
    pub specular_map: Option<usize>,
    /// Flip the normal map's U or V inclination.
    pub invert_u: bool,
    pub invert_v: bool,
}

/// The twelve control channels of thesis Table 6.1, in G-buffer order (map.channel).
pub const CHANNELS: [&str; 12] = [
    "pigment.variation",
    "pigment.application",
    "pigment.density",
    "substrate.distortion",
    "substrate.u_inclination",
    "substrate.v_inclination",
    "edge.intensity",
    "edge.width",
    "edge.transition",
    "abstraction.detail",
    "abstraction.shape",
    "abstraction.blending",
];

/// Procedural noise added to one control channel (thesis 6.1.2, NoiseFX): simplex noise in
/// object space (3D) or over the UVs (2D), times `intensity` / 100, plus `offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelNoise {
    pub enabled: bool,
    pub three_d: bool,
    pub intensity: f32,
    pub scale: f32,
    pub offset: f32,
}

impl Default for ChannelNoise {
    fn default() -> Self {
        // MNPR's defaults: intensity 10, scale 1, no shift, 3D, off.
        ChannelNoise {
            enabled: false,
            three_d: true,
            intensity: 10.0,
            scale: 1.0,
            offset: 0.0,
        }
    }
}

/// Keys accepted in a material's `extras`.
pub const KEYS: &[&str] = &[
    "noise",
    "specular_map",
    "bump_depth",
    "invert_u",
    "invert_v",
    "diffuse_factor",
    "shade_color",
    "shade_override",
    "shade_wrap",
    "cangiante",
    "cangiante_wrap",
    "dilute",
    "dilute_wrap",
    "paper_color",
    "specular_model",
    "specular_roll_off",
    "roll_off_u",
    "roll_off_v",
    "specular_diffusion",
    "specular_transparency",
];

impl Painterly {
    /// `"noise": {"pigment.density": {"intensity": 20, "scale": 2, "offset": 0.1, "mode": "3d"}}`
    fn apply_noise(&mut self, value: &Value, material: &str) -> Vec<String> {
        let mut warnings = Vec::new();
        let Some(map) = value.as_object() else {
            warnings.push(format!(
                "material `{material}`: `noise` must map channels to settings; ignored"
            ));
            return warnings;
        };
        for (channel, settings) in map {
            let Some(c) = CHANNELS.iter().position(|n| n == channel) else {
                warnings.push(format!(
                    "material `{material}`: unknown noise channel `{channel}` ignored (channels: {})",
                    CHANNELS.join(", ")
                ));
                continue;
            };
            let n = &mut self.noise[c];
            n.enabled = true;
            let Some(fields) = settings.as_object() else {
                warnings.push(format!(
                    "material `{material}`: noise `{channel}` must be an object; ignored"
                ));
                n.enabled = false;
                continue;
            };
            for (k, v) in fields {
                let num = v.as_f64().filter(|x| x.is_finite()).map(|x| x as f32);
                match (k.as_str(), num) {
                    ("intensity", Some(x)) => n.intensity = x,
                    ("scale", Some(x)) => n.scale = x,
                    ("offset", Some(x)) => n.offset = x,
                    ("mode", _) => match v.as_str() {
                        Some("2d") => n.three_d = false,
                        Some("3d") => n.three_d = true,
                        _ => warnings.push(format!("material `{material}`: noise `{channel}`.mode must be \"2d\" or \"3d\"; ignored")),
                    },
                    ("enabled", _) => n.enabled = v.as_bool().unwrap_or(true),
                    _ => warnings.push(format!(
                        "material `{material}`: noise `{channel}`: unknown or non-numeric setting `{k}` ignored (intensity, scale, offset, mode, enabled)"
                    )),
                }
            }
        }
        warnings
    }

    /// Defaults for a plain PBR material: Lambert-like diffuse, no cangiante or dilution, a
    /// Blinn highlight sized by the roughness (none for very rough surfaces).
    pub fn from_pbr(roughness: f32, metallic: f32) -> Painterly {
        let roughness = if roughness.is_finite() {
            roughness.clamp(0.0, 1.0)
        } else {
            1.0
        };
        let metallic = if metallic.is_finite() {
            metallic.clamp(0.0, 1.0)
        } else {
            0.0
        };
        Painterly {
            diffuse_factor: 0.8,
            shade_color: [0.0; 3],
            shade_override: false,
            shade_wrap: 0.0,
            cangiante: 0.0,
            cangiante_wrap: 1.0,
            dilute: 0.0,
            dilute_wrap: 1.0,
            paper_color: [1.0; 3],
            specular_model: if roughness < 0.9 {
                SpecularModel::Blinn
            } else {
                SpecularModel::None
            },
            specular_roll_off: roughness.max(0.05),
            roll_off_u: 0.3415,
            roll_off_v: 0.0537,
            specular_diffusion: 1.0,
            specular_transparency: 1.0 - (0.25 + 0.75 * metallic) * (1.0 - roughness),
            noise: [ChannelNoise::default(); 12],
            bump_depth: 1.0,
            specular_map: None,
            invert_u: false,
            invert_v: false,
        }
    }

    /// Applies the painterly keys of a material's `extras`; returns a warning per unknown key
    /// or unusable value (the value is ignored, never a failure).
    pub fn apply_extras(&mut self, extras: &Value, material: &str) -> Vec<String> {
        let mut warnings = Vec::new();
        let Some(map) = extras.as_object() else {
            return warnings;
        };
        for (key, value) in map {
            let bad =
                |why: &str| format!("material `{material}`: extras key `{key}`: {why}; ignored");
            let num = || value.as_f64().filter(|v| v.is_finite()).map(|v| v as f32);
            let color = || -> Option<[f32; 3]> {
                let a = value.as_array()?;
                if a.len() < 3 {
                    return None;
                }
                let c: Vec<f32> = a
                    .iter()
                    .take(3)
                    .filter_map(|v| v.as_f64())
                    .filter(|v| v.is_finite())
                    .map(|v| v as f32)
                    .collect();
                (c.len() == 3).then(|| [c[0], c[1], c[2]])
            };
            let set_num = |slot: &mut f32, warnings: &mut Vec<String>| match num() {
                Some(v) => *slot = v,
                None => warnings.push(bad("expected a finite number")),
            };
            match key.as_str() {
                "diffuse_factor" => set_num(&mut self.diffuse_factor, &mut warnings),
                "shade_wrap" => set_num(&mut self.shade_wrap, &mut warnings),
                "cangiante" => set_num(&mut self.cangiante, &mut warnings),
                "cangiante_wrap" => set_num(&mut self.cangiante_wrap, &mut warnings),
                "dilute" => set_num(&mut self.dilute, &mut warnings),
                "dilute_wrap" => set_num(&mut self.dilute_wrap, &mut warnings),
                "specular_roll_off" => set_num(&mut self.specular_roll_off, &mut warnings),
                "roll_off_u" => set_num(&mut self.roll_off_u, &mut warnings),
                "roll_off_v" => set_num(&mut self.roll_off_v, &mut warnings),
                "specular_diffusion" => set_num(&mut self.specular_diffusion, &mut warnings),
                "specular_transparency" => set_num(&mut self.specular_transparency, &mut warnings),
                "shade_color" => match color() {
                    Some(c) => self.shade_color = c,
                    None => warnings.push(bad("expected [r, g, b]")),
                },
                "paper_color" => match color() {
                    Some(c) => self.paper_color = c,
                    None => warnings.push(bad("expected [r, g, b]")),
                },
                "shade_override" => match value.as_bool() {
                    Some(b) => self.shade_override = b,
                    None => warnings.push(bad("expected true or false")),
                },
                "bump_depth" => set_num(&mut self.bump_depth, &mut warnings),
                "invert_u" | "invert_v" => match value.as_bool() {
                    Some(b) if key == "invert_u" => self.invert_u = b,
                    Some(b) => self.invert_v = b,
                    None => warnings.push(bad("expected true or false")),
                },
                "specular_model" => match value.as_str() {
                    Some("none") => self.specular_model = SpecularModel::None,
                    Some("blinn") => self.specular_model = SpecularModel::Blinn,
                    Some("ward") => self.specular_model = SpecularModel::Ward,
                    _ => warnings.push(bad("expected \"none\", \"blinn\" or \"ward\"")),
                },
                "noise" => warnings.extend(self.apply_noise(value, material)),
                "specular_map" => match value.as_u64() {
                    Some(i) => self.specular_map = Some(i as usize),
                    None => warnings.push(bad("expected the index of a glTF texture")),
                },
                _ => warnings.push(format!(
                    "material `{material}`: unknown extras key `{key}` ignored (painterly keys: {})",
                    KEYS.join(", ")
                )),
            }
        }
        warnings
    }
}

impl Painterly {
    /// The parameters as `extras` keys (what [`Painterly::apply_extras`] reads back):
    /// noise settings only where they differ from the defaults, and the specular map (a
    /// texture of the file) only when `with_textures`.
    pub fn to_extras(
        &self,
        with_noise: bool,
        with_textures: bool,
    ) -> serde_json::Map<String, Value> {
        use serde_json::json;
        let mut m = serde_json::Map::new();
        let model = match self.specular_model {
            SpecularModel::None => "none",
            SpecularModel::Blinn => "blinn",
            SpecularModel::Ward => "ward",
        };
        for (k, v) in [
            ("diffuse_factor", json!(self.diffuse_factor)),
            ("shade_color", json!(self.shade_color)),
            ("shade_override", json!(self.shade_override)),
            ("shade_wrap", json!(self.shade_wrap)),
            ("cangiante", json!(self.cangiante)),
            ("cangiante_wrap", json!(self.cangiante_wrap)),
            ("dilute", json!(self.dilute)),
            ("dilute_wrap", json!(self.dilute_wrap)),
            ("paper_color", json!(self.paper_color)),
            ("specular_model", json!(model)),
            ("specular_roll_off", json!(self.specular_roll_off)),
            ("roll_off_u", json!(self.roll_off_u)),
            ("roll_off_v", json!(self.roll_off_v)),
            ("specular_diffusion", json!(self.specular_diffusion)),
            ("specular_transparency", json!(self.specular_transparency)),
            ("bump_depth", json!(self.bump_depth)),
            ("invert_u", json!(self.invert_u)),
            ("invert_v", json!(self.invert_v)),
        ] {
            m.insert(k.to_string(), v);
        }
        if with_noise {
            let mut noise = serde_json::Map::new();
            for (name, n) in CHANNELS.iter().zip(&self.noise) {
                if *n != ChannelNoise::default() {
                    noise.insert(name.to_string(), n.to_json());
                }
            }
            if !noise.is_empty() {
                m.insert("noise".to_string(), Value::Object(noise));
            }
        }
        if with_textures && let Some(t) = self.specular_map {
            m.insert("specular_map".to_string(), json!(t));
        }
        m
    }
}

impl ChannelNoise {
    /// The settings as a `noise` entry of `extras`.
    pub fn to_json(&self) -> Value {
        serde_json::json!({
            "enabled": self.enabled,
            "mode": if self.three_d { "3d" } else { "2d" },
            "intensity": self.intensity,
            "scale": self.scale,
            "offset": self.offset,
        })
    }
}

/// The style's material overrides: parameters of the `scene` kind that move the painterly
/// material of every object towards one value (thesis 5.4 and 6.3: a style adjusts the
/// materials, e.g. charcoal's black tint and higher diffuse factor). Each override is a value
/// and a mix: 0 keeps every object's own value (the default, so scenes render as authored),
/// 1 gives every object the style's value, in between blends linearly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaterialOverrides {
    /// Multiplied into the base colour: C' = C · ((1 − m) + m · tint).
    pub tint: [f32; 3],
    pub tint_mix: f32,
    /// d_f of eq. 4.1.
    pub diffuse_factor: f32,
    pub diffuse_factor_mix: f32,
    /// s_w of eq. 4.3.
    pub shade_wrap: f32,
    pub shade_wrap_mix: f32,
    /// C_s of eqs. 4.2 and 4.4.
    pub shade_color: [f32; 3],
    pub shade_color_mix: f32,
    /// c of eq. 4.7.
    pub cangiante: f32,
    pub cangiante_mix: f32,
    /// d of eq. 4.8.
    pub dilute: f32,
    pub dilute_mix: f32,
    /// 0 full highlight, 1 none.
    pub specular_transparency: f32,
    pub specular_transparency_mix: f32,
}

/// The override parameters of the `scene` kind (the compiler lists them in the plan).
pub use crate::compile::MATERIAL_OVERRIDES as OVERRIDES;

impl Default for MaterialOverrides {
    /// The descriptor's defaults: every mix 0, so nothing changes.
    fn default() -> Self {
        MaterialOverrides {
            tint: [1.0; 3],
            tint_mix: 0.0,
            diffuse_factor: 0.8,
            diffuse_factor_mix: 0.0,
            shade_wrap: 0.0,
            shade_wrap_mix: 0.0,
            shade_color: [0.0; 3],
            shade_color_mix: 0.0,
            cangiante: 0.0,
            cangiante_mix: 0.0,
            dilute: 0.0,
            dilute_mix: 0.0,
            specular_transparency: 1.0,
            specular_transparency_mix: 0.0,
        }
    }
}

impl MaterialOverrides {
    /// Reads the overrides from a scene node's resolved parameters; a missing or mistyped
    /// value keeps its default (the compiler has validated them against the descriptor). Mixes
    /// are clamped to [0, 1] and non-finite values ignored, so no value reaches the shader as
    /// NaN.
    pub fn from_params(
        params: &std::collections::BTreeMap<String, crate::graph::ParamValue>,
    ) -> MaterialOverrides {
        use crate::graph::ParamValue;
        let number = |name: &str, default: f32| match params.get(name) {
            Some(ParamValue::Number(v)) if v.is_finite() => *v as f32,
            _ => default,
        };
        let mix = |name: &str| number(name, 0.0).clamp(0.0, 1.0);
        let color = |name: &str, default: [f32; 3]| match params.get(name) {
            Some(ParamValue::Vector(v))
                if v.len() >= 3 && v.iter().take(3).all(|x| x.is_finite()) =>
            {
                [v[0] as f32, v[1] as f32, v[2] as f32]
            }
            _ => default,
        };
        let d = MaterialOverrides::default();
        MaterialOverrides {
            tint: color("tint", d.tint),
            tint_mix: mix("tint_mix"),
            diffuse_factor: number("diffuse_factor", d.diffuse_factor),
            diffuse_factor_mix: mix("diffuse_factor_mix"),
            shade_wrap: number("shade_wrap", d.shade_wrap),
            shade_wrap_mix: mix("shade_wrap_mix"),
            shade_color: color("shade_color", d.shade_color),
            shade_color_mix: mix("shade_color_mix"),
            cangiante: number("cangiante", d.cangiante),
            cangiante_mix: mix("cangiante_mix"),
            dilute: number("dilute", d.dilute),
            dilute_mix: mix("dilute_mix"),
            specular_transparency: number("specular_transparency", d.specular_transparency),
            specular_transparency_mix: mix("specular_transparency_mix"),
        }
    }

    /// The mixes in [`OVERRIDES`] order.
    pub fn mixes(&self) -> [f32; 7] {
        [
            self.tint_mix,
            self.diffuse_factor_mix,
            self.shade_wrap_mix,
            self.shade_color_mix,
            self.cangiante_mix,
            self.dilute_mix,
            self.specular_transparency_mix,
        ]
    }

    /// Whether no override changes anything (every mix 0).
    pub fn is_identity(&self) -> bool {
        self.mixes().iter().all(|m| *m == 0.0)
    }
}
