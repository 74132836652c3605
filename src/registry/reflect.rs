//! Reflection of a kind's WGSL with naga and the checks that it agrees with the descriptor.

use super::descriptor::{Descriptor, ParamType, PassDesc};
use super::shader::ComposedShader;
use super::socket::SocketType;
use naga::{AddressSpace, ImageClass, ImageDimension, ScalarKind, TypeInner};

/// How a uniform member is laid out (offsets come from naga's layouter).
#[derive(Debug, Clone, PartialEq)]
pub struct UniformField {
    pub param: String,
    pub offset: u32,
    pub ty: ParamType,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct UniformLayout {
    pub fields: Vec<UniformField>,
    /// Size of the struct, rounded up to 16 bytes for the uniform buffer.
    pub size: u32,
    pub binding: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplerKind {
    /// Bilinear, clamp to edge (binding named `linear_sampler`).
    Linear,
    /// Nearest, clamp to edge (binding named `point_sampler`).
    Point,
}

#[derive(Debug, Clone, PartialEq)]
pub enum BindingKind {
    Params,
    /// The runtime's per-pass `atelier::frame::Frame` uniform at @group(1) @binding(0).
    Frame,
    /// A texture read by the pass; the name is an input socket or an internal target.
    Texture(String),
    /// A file texture: the image named by the `Text` parameter of the same name, at its own
    /// size, values as stored (no colour conversion).
    File(String),
    Sampler(SamplerKind),
}

#[derive(Debug, Clone, PartialEq)]
pub struct ReflectedBinding {
    pub binding: u32,
    pub kind: BindingKind,
}

/// One pass as the GPU runs it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectedPass {
    pub name: String,
    pub entry: String,
    /// Bindings of group 0 the entry point uses.
    pub bindings: Vec<ReflectedBinding>,
    /// Output target names in location order.
    pub outputs: Vec<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Reflection {
    pub uniform: Option<UniformLayout>,
    pub passes: Vec<ReflectedPass>,
}

fn param_type_matches(ty: ParamType, inner: &TypeInner) -> bool {
    use naga::{Scalar, VectorSize};
    matches!(
        (ty, inner),
        (ParamType::Float, TypeInner::Scalar(Scalar::F32))
            | (ParamType::Int, TypeInner::Scalar(Scalar::I32))
            | (
                ParamType::Bool | ParamType::Enum,
                TypeInner::Scalar(Scalar::U32)
            )
            | (
                ParamType::Color,
                TypeInner::Vector {
                    size: VectorSize::Quad,
                    scalar: Scalar::F32,
                },
            )
            | (
                ParamType::Vec2,
                TypeInner::Vector {
                    size: VectorSize::Bi,
                    scalar: Scalar::F32,
                },
            )
    )
}

fn wgsl_for(ty: ParamType) -> &'static str {
    match ty {
        ParamType::Float => "f32",
        ParamType::Int => "i32",
        ParamType::Bool | ParamType::Enum => "u32",
        ParamType::Color => "vec4<f32>",
        ParamType::Vec2 => "vec2<f32>",
        ParamType::Text => "(not in the uniform)",
    }
}

fn output_type_ok(ty: SocketType, inner: &TypeInner) -> bool {
    match inner {
        TypeInner::Scalar(s) if s.kind == ScalarKind::Float => ty.channels() == 1,
        TypeInner::Vector { size, scalar } if scalar.kind == ScalarKind::Float => {
            (*size as u32) >= ty.channels()
        }
        _ => false,
    }
}

/// Checks the composed WGSL against the descriptor. Each message names the WGSL item and the
/// descriptor entry that disagree; the caller prefixes both file names.
pub fn reflect(desc: &Descriptor, shader: &ComposedShader) -> Result<Reflection, Vec<String>> {
    let mut errors = Vec::new();
    let globals = Globals::collect(desc, &shader.module, &mut errors);
    globals.check_declared(desc, &mut errors);
    let passes = desc
        .passes
        .iter()
        .filter_map(|pass| reflect_pass(desc, shader, &globals, pass, &mut errors))
        .collect();
    if errors.is_empty() {
        Ok(Reflection {
            uniform: globals.uniform,
            passes,
        })
    } else {
        Err(errors)
    }
}

type Global = naga::Handle<naga::GlobalVariable>;

/// The module's bound globals, sorted by what they are for.
#[derive(Default)]
struct Globals {
    uniform: Option<UniformLayout>,
    params: Option<Global>,
    frame: Option<Global>,
    /// Textures read by passes: (global, input or internal name, binding).
    textures: Vec<(Global, String, u32)>,
    /// File textures: (global, `Text` parameter name, binding).
    files: Vec<(Global, String, u32)>,
    samplers: Vec<(Global, SamplerKind, u32)>,
}

/// What a `texture_2d<f32>` binding stands for.
enum TextureUse {
    Pass,
    File,
}

impl Globals {
    fn collect(desc: &Descriptor, module: &naga::Module, errors: &mut Vec<String>) -> Globals {
        let mut globals = Globals::default();
        for (handle, var) in module.global_variables.iter() {
            let name = var.name.clone().unwrap_or_default();
            let Some(binding) = &var.binding else {
                continue;
            };
            if binding.group == 1 && binding.binding == 0 && var.space == AddressSpace::Uniform {
                match &module.types[var.ty].inner {
                    TypeInner::Struct { span: 32, .. } => globals.frame = Some(handle),
                    _ => errors.push(
                        "@group(1) @binding(0) is reserved for `atelier::frame::frame`; import it instead of declaring it"
                            .to_string(),
                    ),
                }
                continue;
            }
            if binding.group != 0 {
                errors.push(format!(
                    "`{name}` is bound to @group({}); node shaders use @group(0) (and import the frame uniform)",
                    binding.group
                ));
                continue;
            }
            let at = binding.binding;
            match (&var.space, &module.types[var.ty].inner) {
                (AddressSpace::Uniform, TypeInner::Struct { members, span }) => {
                    if name != "params" {
                        errors.push(format!(
                            "uniform `{name}` (binding {at}) must be named `params`"
                        ));
                        continue;
                    }
                    globals.params = Some(handle);
                    globals.uniform = Some(uniform_layout(desc, module, members, *span, at, errors));
                }
                (AddressSpace::Handle, TypeInner::Image { dim, arrayed, class }) => {
                    match texture_use(desc, &name, *dim, *arrayed, class, at, errors) {
                        Some(TextureUse::File) => globals.files.push((handle, name, at)),
                        Some(TextureUse::Pass) => globals.textures.push((handle, name, at)),
                        None => {}
                    }
                }
                (AddressSpace::Handle, TypeInner::Sampler { comparison: false }) => {
                    let kind = match name.as_str() {
                        "linear_sampler" => SamplerKind::Linear,
                        "point_sampler" => SamplerKind::Point,
                        _ => {
                            errors.push(format!(
                                "sampler `{name}` must be named `linear_sampler` or `point_sampler`"
                            ));
                            continue;
                        }
                    };
                    globals.samplers.push((handle, kind, at));
                }
                _ => errors.push(format!(
                    "binding `{name}` (binding {at}) is neither `params`, a texture_2d<f32> nor a sampler"
                )),
            }
        }
        globals
    }

    /// Every declared parameter has a uniform (unless all are `Text`), every input socket a
    /// texture.
    fn check_declared(&self, desc: &Descriptor, errors: &mut Vec<String>) {
        if !desc.params.iter().all(|p| p.ty == ParamType::Text) && self.params.is_none() {
            errors.push(format!(
                "the descriptor declares parameters [{}] but the WGSL has no `var<uniform> params`",
                desc.params
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        for input in &desc.inputs {
            if !self.textures.iter().any(|(_, n, _)| n == &input.name) {
                errors.push(format!(
                    "input socket `{}` has no `var {}: texture_2d<f32>` in the WGSL",
                    input.name, input.name
                ));
            }
        }
    }
}

/// The `params` struct's members matched to the descriptor's parameters, both ways.
fn uniform_layout(
    desc: &Descriptor,
    module: &naga::Module,
    members: &[naga::StructMember],
    span: u32,
    binding: u32,
    errors: &mut Vec<String>,
) -> UniformLayout {
    let mut fields = Vec::new();
    for m in members {
        let mname = m.name.clone().unwrap_or_default();
        match desc.param(&mname) {
            None => errors.push(format!(
                "uniform member `params.{mname}` has no parameter `{mname}` in the descriptor"
            )),
            Some(p) if !param_type_matches(p.ty, &module.types[m.ty].inner) => {
                errors.push(format!(
                    "`params.{mname}` has WGSL type {} but parameter `{mname}` is {:?}, which needs {}",
                    type_name(module, m.ty),
                    p.ty,
                    wgsl_for(p.ty)
                ))
            }
            Some(p) => fields.push(UniformField {
                param: mname,
                offset: m.offset,
                ty: p.ty,
            }),
        }
    }
    for p in &desc.params {
        if p.ty != ParamType::Text && !members.iter().any(|m| m.name.as_deref() == Some(&p.name)) {
            errors.push(format!(
                "parameter `{}` is missing from the WGSL struct of `params` (add `{}: {}`)",
                p.name,
                p.name,
                wgsl_for(p.ty)
            ));
        }
    }
    UniformLayout {
        fields,
        size: span.div_ceil(16) * 16,
        binding,
    }
}

/// A texture binding must be `texture_2d<f32>` named after a `Text` parameter (a file
/// texture), an input socket or an internal target; `None` after an error.
fn texture_use(
    desc: &Descriptor,
    name: &str,
    dim: ImageDimension,
    arrayed: bool,
    class: &ImageClass,
    binding: u32,
    errors: &mut Vec<String>,
) -> Option<TextureUse> {
    let sampled_float = matches!(
        class,
        ImageClass::Sampled {
            kind: ScalarKind::Float,
            multi: false
        }
    );
    if dim != ImageDimension::D2 || arrayed || !sampled_float {
        errors.push(format!(
            "texture `{name}` (binding {binding}) must be `texture_2d<f32>`"
        ));
        return None;
    }
    if desc.param(name).is_some_and(|p| p.ty == ParamType::Text) {
        return Some(TextureUse::File);
    }
    if desc.input(name).is_none() && !desc.internals.iter().any(|s| s.name == name) {
        errors.push(format!(
            "texture `{name}` (binding {binding}) matches no input socket, internal target or `Text` parameter (file texture); the descriptor has inputs [{}]",
            desc.inputs.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")
        ));
        return None;
    }
    Some(TextureUse::Pass)
}

/// One pass: its entry point, the bindings it uses and its outputs checked against the
/// descriptor; `None` when the entry point is missing.
fn reflect_pass(
    desc: &Descriptor,
    shader: &ComposedShader,
    globals: &Globals,
    pass: &PassDesc,
    errors: &mut Vec<String>,
) -> Option<ReflectedPass> {
    let module = &shader.module;
    let Some(index) = module
        .entry_points
        .iter()
        .position(|e| e.name == pass.entry && e.stage == naga::ShaderStage::Fragment)
    else {
        errors.push(format!(
            "pass `{}` names fragment entry point `{}`, which the WGSL does not define",
            pass.name, pass.entry
        ));
        return None;
    };
    let uses = shader.info.get_entry_point(index);
    let bindings = pass_bindings(globals, pass, |h| !uses[h].is_empty(), errors);
    check_outputs(desc, module, &module.entry_points[index], pass, errors);
    Some(ReflectedPass {
        name: pass.name.clone(),
        entry: pass.entry.clone(),
        bindings,
        outputs: pass.outputs.clone(),
    })
}

/// The bindings an entry point uses (`used`), in the order the executor binds them; a
/// texture read but not listed among the pass's inputs is an error.
fn pass_bindings(
    globals: &Globals,
    pass: &PassDesc,
    used: impl Fn(Global) -> bool,
    errors: &mut Vec<String>,
) -> Vec<ReflectedBinding> {
    let mut bindings = Vec::new();
    if let (Some(h), Some(u)) = (globals.params, &globals.uniform)
        && used(h)
    {
        bindings.push(ReflectedBinding {
            binding: u.binding,
            kind: BindingKind::Params,
        });
    }
    if let Some(h) = globals.frame
        && used(h)
    {
        bindings.push(ReflectedBinding {
            binding: 0,
            kind: BindingKind::Frame,
        });
    }
    for (h, name, binding) in &globals.textures {
        if !used(*h) {
            continue;
        }
        if !pass.inputs.contains(name) {
            errors.push(format!(
                "entry point `{}` reads texture `{name}`, but pass `{}` lists inputs [{}]",
                pass.entry,
                pass.name,
                pass.inputs.join(", ")
            ));
        }
        bindings.push(ReflectedBinding {
            binding: *binding,
            kind: BindingKind::Texture(name.clone()),
        });
    }
    for (h, name, binding) in &globals.files {
        if used(*h) {
            bindings.push(ReflectedBinding {
                binding: *binding,
                kind: BindingKind::File(name.clone()),
            });
        }
    }
    for (h, kind, binding) in &globals.samplers {
        if used(*h) {
            bindings.push(ReflectedBinding {
                binding: *binding,
                kind: BindingKind::Sampler(*kind),
            });
        }
    }
    bindings
}

/// Fragment outputs (a struct of @location members, or one @location(0) value) against the
/// pass's outputs: as many, without gaps, each with enough float channels.
fn check_outputs(
    desc: &Descriptor,
    module: &naga::Module,
    entry: &naga::EntryPoint,
    pass: &PassDesc,
    errors: &mut Vec<String>,
) {
    let mut locations: Vec<(u32, naga::Handle<naga::Type>)> = Vec::new();
    if let Some(result) = &entry.function.result {
        match (&result.binding, &module.types[result.ty].inner) {
            (Some(naga::Binding::Location { location, .. }), _) => {
                locations.push((*location, result.ty))
            }
            (None, TypeInner::Struct { members, .. }) => {
                for m in members {
                    if let Some(naga::Binding::Location { location, .. }) = m.binding {
                        locations.push((location, m.ty));
                    }
                }
            }
            _ => {}
        }
    }
    locations.sort_by_key(|(l, _)| *l);
    if locations.len() != pass.outputs.len() {
        errors.push(format!(
            "entry point `{}` writes {} colour output(s) but pass `{}` declares {} output(s) [{}]",
            pass.entry,
            locations.len(),
            pass.name,
            pass.outputs.len(),
            pass.outputs.join(", ")
        ));
    }
    for (i, (location, ty)) in locations.iter().enumerate() {
        if *location != i as u32 {
            errors.push(format!(
                "entry point `{}` output locations must be 0..{} without gaps (found @location({location}))",
                pass.entry,
                locations.len()
            ));
            break;
        }
        if let Some(target) = pass.outputs.get(i).and_then(|n| desc.target(n))
            && !output_type_ok(target.ty, &module.types[*ty].inner)
        {
            errors.push(format!(
                "entry point `{}` @location({i}) is {} but output `{}` is {:?} ({} channel(s))",
                pass.entry,
                type_name(module, *ty),
                target.name,
                target.ty,
                target.ty.channels()
            ));
        }
    }
}

fn type_name(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    match &module.types[ty].inner {
        TypeInner::Scalar(s) => scalar_name(*s).to_string(),
        TypeInner::Vector { size, scalar } => {
            format!("vec{}<{}>", *size as u32, scalar_name(*scalar))
        }
        TypeInner::Struct { .. } => "a struct".to_string(),
        _ => "a non-numeric type".to_string(),
    }
}

fn scalar_name(s: naga::Scalar) -> &'static str {
    match (s.kind, s.width) {
        (ScalarKind::Float, 4) => "f32",
        (ScalarKind::Float, 2) => "f16",
        (ScalarKind::Sint, 4) => "i32",
        (ScalarKind::Uint, 4) => "u32",
        (ScalarKind::Bool, _) => "bool",
        _ => "scalar",
    }
}
