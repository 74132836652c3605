//! Validation of a parsed descriptor and of parameter values against their descriptors: what a
//! kind must satisfy before its WGSL is even composed.

use super::{Builtin, Condition, Descriptor, ParamDesc, ParamError, ParamType, ParamValue};
use super::{Precision, SocketType};

/// Validates a parameter value against its descriptor: type, vector length, finiteness as the
/// 32-bit float the shader reads, enum index and the descriptor's range. Every value that
/// reaches a kind (graph, exposed default, request, preset, tier) passes here.
pub fn validate_param(p: &ParamDesc, v: &ParamValue) -> Result<(), ParamError> {
    let right_length = match (p.ty, v) {
        (ParamType::Float | ParamType::Int | ParamType::Enum, ParamValue::Number(_))
        | (ParamType::Bool, ParamValue::Bool(_))
        | (ParamType::Text, ParamValue::Text(_)) => true,
        (ParamType::Color, ParamValue::Vector(c)) => matches!(c.len(), 3 | 4),
        (ParamType::Vec2, ParamValue::Vector(c)) => c.len() == 2,
        _ => {
            return Err(ParamError::WrongType {
                param: p.name.clone(),
                ty: p.ty,
                value: v.clone(),
            });
        }
    };
    if !right_length {
        return Err(ParamError::WrongLength {
            param: p.name.clone(),
            ty: p.ty,
            value: v.clone(),
        });
    }
    let numbers: &[f64] = match v {
        ParamValue::Number(x) => std::slice::from_ref(x),
        ParamValue::Vector(xs) => xs,
        _ => &[],
    };
    if numbers.iter().any(|x| !x.is_finite()) {
        return Err(ParamError::NotFinite {
            param: p.name.clone(),
            value: v.clone(),
        });
    }
    // The finite check above is on the f64 as written; the shader gets it as f32.
    if numbers.iter().any(|x| !(*x as f32).is_finite()) {
        return Err(ParamError::Overflow {
            param: p.name.clone(),
            value: v.clone(),
        });
    }
    if p.ty == ParamType::Enum
        && let Some(&i) = numbers.first()
        && (i < 0.0 || i.fract() != 0.0 || i as usize >= p.options.len())
    {
        return Err(ParamError::NotAnOption {
            param: p.name.clone(),
            index: i,
            options: p.options.clone(),
        });
    }
    if let (Some((lo, hi)), ParamValue::Number(x)) = (p.range, v)
        && matches!(p.ty, ParamType::Float | ParamType::Int)
        && lo <= hi
        && !(lo..=hi).contains(x)
    {
        return Err(ParamError::OutOfRange {
            param: p.name.clone(),
            value: *x,
            lo,
            hi,
        });
    }
    Ok(())
}

/// Every problem of a parsed descriptor, in words (an empty list: the kind may load).
pub(crate) fn check_descriptor(desc: &Descriptor) -> Vec<String> {
    let mut errors = Vec::new();
    if desc.category == super::Category::Group {
        errors.push(
            "category `Group` is for node groups (groups/), not for node kinds; pick another"
                .to_string(),
        );
    }
    if desc.name.contains(':') || desc.name.contains('/') {
        errors.push(format!(
            "the name `{}` may not hold `:` or `/` (`group:NAME` names node groups, `/` paths into them)",
            desc.name
        ));
    }
    check_sockets(desc, &mut errors);
    check_params(desc, &mut errors);
    check_passes(desc, &mut errors);
    check_tiers(desc, &mut errors);
    check_bypass_and_identity(desc, &mut errors);
    errors
}

fn check_sockets(desc: &Descriptor, errors: &mut Vec<String>) {
    if desc.outputs.len() + desc.internals.len() > 64 {
        errors.push("a kind has at most 64 outputs and internal targets".to_string());
    }
    let mut names = std::collections::BTreeSet::new();
    for s in desc
        .inputs
        .iter()
        .chain(&desc.outputs)
        .chain(&desc.internals)
    {
        let is_output_named_like_input =
            desc.output(&s.name).is_some() && desc.input(&s.name).is_some();
        if !names.insert(s.name.clone()) && !is_output_named_like_input {
            errors.push(format!("socket name `{}` is used twice", s.name));
        }
        if s.name.contains('.') || s.name.is_empty() {
            errors.push(format!(
                "socket name `{}` must be non-empty and contain no `.`",
                s.name
            ));
        }
    }
}

fn check_params(desc: &Descriptor, errors: &mut Vec<String>) {
    for p in &desc.params {
        // A default outside the range gets its own message below.
        match validate_param(p, &p.default) {
            Ok(()) | Err(ParamError::OutOfRange { .. }) => {}
            Err(e) => errors.push(format!("parameter `{}` default: {e}", p.name)),
        }
        if let (Some((lo, hi)), ParamValue::Number(d)) = (p.range, &p.default) {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                errors.push(format!(
                    "parameter `{}` has an invalid range ({lo}, {hi})",
                    p.name
                ));
            } else if *d < lo || *d > hi {
                errors.push(format!(
                    "parameter `{}` default {d} is outside its range ({lo}, {hi})",
                    p.name
                ));
            }
        }
    }
}

/// Built-in or shader, and passes that name the kind's own targets.
fn check_passes(desc: &Descriptor, errors: &mut Vec<String>) {
    match (desc.builtin, &desc.shader) {
        (None, None) => errors.push("a node kind needs `shader` (or is built in)".to_string()),
        (Some(Builtin::Image | Builtin::Output), Some(_)) => {
            errors.push("built-in kinds `image` and `output` take no shader".to_string())
        }
        _ => {}
    }
    for pass in &desc.passes {
        for n in pass.inputs.iter().chain(&pass.outputs) {
            if desc.target(n).is_none() {
                errors.push(format!(
                    "pass `{}` names `{n}`, which is not an input, output or internal target",
                    pass.name
                ));
            }
        }
        for n in &pass.outputs {
            if desc.input(n).is_some() && desc.output(n).is_none() {
                errors.push(format!("pass `{}` writes input `{n}`", pass.name));
            }
        }
    }
}

fn check_tiers(desc: &Descriptor, errors: &mut Vec<String>) {
    for (tier, o) in &desc.tiers {
        for (name, v) in &o.params {
            match desc.param(name) {
                None => errors.push(format!(
                    "tier {tier:?} overrides unknown parameter `{name}`"
                )),
                Some(p) => {
                    if let Err(e) = validate_param(p, v) {
                        errors.push(format!("tier {tier:?} parameter `{name}`: {e}"));
                    }
                }
            }
        }
        if let Some(s) = o.scale
            && !(s.is_finite() && s > 0.0 && s <= 4.0)
        {
            errors.push(format!("tier {tier:?} scale {s} must be in (0, 4]"));
        }
        for (name, prec) in &o.precision {
            match desc.target(name) {
                None => errors.push(format!(
                    "tier {tier:?} sets the precision of unknown target `{name}`"
                )),
                Some(s) if s.ty == SocketType::Depth && *prec == Precision::Half => errors.push(
                    format!("tier {tier:?} cannot make depth target `{name}` half precision"),
                ),
                _ => {}
            }
        }
    }
}

fn check_bypass_and_identity(desc: &Descriptor, errors: &mut Vec<String>) {
    for (out, inp) in &desc.bypass {
        match (desc.output(out), desc.input(inp)) {
            (Some(o), Some(i)) if o.ty == i.ty => {}
            (Some(_), Some(_)) => {
                errors.push(format!("bypass `{out}` ← `{inp}` joins different types"))
            }
            _ => errors.push(format!("bypass `{out}` ← `{inp}` names an unknown socket")),
        }
    }
    if let Some(cond) = &desc.identity {
        match Condition::parse(cond) {
            Err(e) => errors.push(format!("identity condition `{cond}`: {e}")),
            Ok(c) => {
                for name in c.params() {
                    if desc.param(&name).is_none() {
                        errors.push(format!(
                            "identity condition names unknown parameter `{name}`"
                        ));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn param(ty: ParamType, options: &[&str]) -> ParamDesc {
        ParamDesc {
            name: "mode".to_string(),
            ty,
            default: ParamValue::Number(0.0),
            range: None,
            step: None,
            options: options.iter().map(|s| s.to_string()).collect(),
            label: String::new(),
            doc: String::new(),
        }
    }

    #[test]
    fn a_refused_value_names_its_parameter_and_why() {
        let e = validate_param(
            &param(ParamType::Enum, &["a", "b"]),
            &ParamValue::Number(2.0),
        )
        .expect_err("index 2 of two options");
        assert_eq!(e.param(), "mode");
        assert_eq!(
            e.to_string(),
            r#"enum value 2 is not an index into options ["a", "b"]"#
        );
        let e = validate_param(&param(ParamType::Vec2, &[]), &ParamValue::Bool(true))
            .expect_err("a bool is no vec2");
        assert!(
            matches!(
                &e,
                ParamError::WrongType {
                    ty: ParamType::Vec2,
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(e.to_string(), "value true does not fit a Vec2 parameter");
        let e = validate_param(&param(ParamType::Float, &[]), &ParamValue::Number(f64::NAN))
            .expect_err("NaN");
        assert!(matches!(e, ParamError::NotFinite { .. }), "{e:?}");
    }

    /// What the shader reads: f32 (1e300 and 3.5e38 overflow it, f32::MAX does not), inside
    /// the declared range (its ends included), vectors of their type's length.
    #[test]
    fn values_are_checked_as_the_shader_reads_them() {
        let free = param(ParamType::Float, &[]);
        let e = validate_param(&free, &ParamValue::Number(1e300)).expect_err("1e300");
        assert_eq!(
            e.to_string(),
            "value 1e300 overflows the 32-bit float the shader reads (magnitude at most 3.4028235e38)"
        );
        assert!(matches!(
            validate_param(&free, &ParamValue::Number(-3.5e38)),
            Err(ParamError::Overflow { .. })
        ));
        assert_eq!(
            validate_param(&free, &ParamValue::Number(f64::from(f32::MAX))),
            Ok(())
        );
        let mut ranged = param(ParamType::Float, &[]);
        ranged.range = Some((1.0, 4.0));
        for ok in [1.0, 2.5, 4.0] {
            assert_eq!(validate_param(&ranged, &ParamValue::Number(ok)), Ok(()));
        }
        let e = validate_param(&ranged, &ParamValue::Number(-1.0)).expect_err("below");
        assert_eq!(e.to_string(), "value -1 is outside its range (1, 4)");
        assert_eq!(e.param(), "mode");
        let e = validate_param(&ranged, &ParamValue::Number(4.5)).expect_err("above");
        assert_eq!(e.to_string(), "value 4.5 is outside its range (1, 4)");
        let e = validate_param(
            &param(ParamType::Vec2, &[]),
            &ParamValue::Vector(vec![1.0, 2.0, 3.0]),
        )
        .expect_err("three numbers");
        assert_eq!(
            e.to_string(),
            "a Vec2 parameter takes 2 numbers; value (1, 2, 3) has 3"
        );
        let e = validate_param(
            &param(ParamType::Color, &[]),
            &ParamValue::Vector(vec![1.0; 2]),
        )
        .expect_err("two numbers");
        assert_eq!(
            e.to_string(),
            "a Color parameter takes 3 or 4 numbers; value (1, 1) has 2"
        );
    }
}
