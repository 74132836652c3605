//! naga's validation errors in the words of a node author: types by WGSL name instead of
//! arena handles (`Some([17])`), binding numbers instead of `Bindings for [2]`, and the span
//! of the statement at fault (the `return`, not the `let` whose value it returns).

use naga::common::wgsl::TypeContext;
use naga::valid::{EntryPointError, FunctionError, ValidationError};
use naga::{Block, Expression, Function, Handle, Module, Span, Statement};

/// A validation error said again, with the span to report it at (in the module's spans).
#[derive(Debug, Clone)]
pub struct Explained {
    pub message: String,
    pub span: Option<Span>,
}

/// naga_oil appends `X_naga_oil_mod_X<module name, base32>X` to every imported name.
const DECORATION: &str = "X_naga_oil_mod_X";

/// Removes naga_oil's module decorations, so imported names read as they were written.
pub fn undecorate(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(DECORATION) {
        out.push_str(&rest[..at]);
        let after = &rest[at + DECORATION.len()..];
        // The encoded module name is upper-case letters and digits and ends with an `X`,
        // which is itself an upper-case letter: the decoration ends at the run's last `X`.
        let run = after
            .find(|c: char| !(c.is_ascii_uppercase() || c.is_ascii_digit()))
            .unwrap_or(after.len());
        match after[..run].rfind('X') {
            Some(x) => rest = &after[x + 1..],
            None => {
                out.push_str(DECORATION);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

fn type_name(module: &Module, ty: Handle<naga::Type>) -> String {
    undecorate(&module.to_ctx().type_to_string(ty))
}

/// The WGSL type of an expression of `function`, when naga can resolve it.
fn expression_type(
    module: &Module,
    function: &Function,
    expr: Handle<Expression>,
) -> Option<String> {
    let ctx = naga::proc::ResolveContext::with_locals(
        module,
        &function.local_variables,
        &function.arguments,
    );
    let mut typifier = naga::front::Typifier::new();
    typifier.grow(expr, &function.expressions, &ctx).ok()?;
    Some(undecorate(
        &module.to_ctx().type_resolution_to_string(&typifier[expr]),
    ))
}

/// The span of the `return` statement that returns `value`, searched through nested blocks.
fn return_span(block: &Block, value: Option<Handle<Expression>>) -> Option<Span> {
    for (statement, span) in block.span_iter() {
        let found = match statement {
            Statement::Return { value: v } if *v == value => Some(*span),
            Statement::Block(b) => return_span(b, value),
            Statement::If { accept, reject, .. } => {
                return_span(accept, value).or_else(|| return_span(reject, value))
            }
            Statement::Switch { cases, .. } => {
                cases.iter().find_map(|c| return_span(&c.body, value))
            }
            Statement::Loop {
                body, continuing, ..
            } => return_span(body, value).or_else(|| return_span(continuing, value)),
            _ => None,
        };
        if found.is_some() {
            return found;
        }
    }
    None
}

fn explain_return(
    module: &Module,
    function: &Function,
    function_name: &str,
    value: Option<Handle<Expression>>,
    expected: Option<Handle<naga::Type>>,
) -> Explained {
    let given = match value {
        Some(h) => expression_type(module, function, h).unwrap_or_else(|| "a value".to_string()),
        None => "nothing".to_string(),
    };
    let declared = match expected {
        Some(t) => type_name(module, t),
        None => "nothing".to_string(),
    };
    let mut message = format!(
        "`return` gives {given}, but `{}` is declared to return {declared}",
        undecorate(function_name)
    );
    if given.starts_with("vec3<") && declared.starts_with("vec4<") {
        message.push_str(
            "; a colour output is four channels: return `vec4<f32>(rgb, 1.0)` or keep an input's alpha",
        );
    }
    let span = return_span(&function.body, value)
        .or_else(|| value.map(|h| function.expressions.get_span(h)));
    Explained { message, span }
}

fn explain_collision(
    module: &Module,
    entry_point: &str,
    var: Handle<naga::GlobalVariable>,
) -> Option<Explained> {
    let global = module.global_variables.try_get(var).ok()?;
    let binding = global.binding.as_ref()?;
    let name = |g: &naga::GlobalVariable| undecorate(g.name.as_deref().unwrap_or("(unnamed)"));
    let other = module
        .global_variables
        .iter()
        .find(|(h, g)| *h != var && g.binding.as_ref() == Some(binding))
        .map(|(_, g)| name(g));
    let free = module
        .global_variables
        .iter()
        .filter_map(|(_, g)| g.binding.as_ref())
        .filter(|b| b.group == binding.group)
        .map(|b| b.binding + 1)
        .max()
        .unwrap_or(0);
    let shared = match other {
        Some(other) => format!("`{other}` and `{}` both use", name(global)),
        None => format!("`{}` uses", name(global)),
    };
    Some(Explained {
        message: format!(
            "{shared} @group({}) @binding({}), and entry point `{entry_point}` reads both; give each resource its own binding number (@binding({free}) is free)",
            binding.group, binding.binding
        ),
        span: Some(module.global_variables.get_span(var)),
    })
}

/// Says a validation error again with the module it was found in, or `None` when naga's own
/// text is already the best there is.
pub fn explain(error: &ValidationError, module: &Module) -> Option<Explained> {
    match error {
        ValidationError::EntryPoint { name, source, .. } => {
            let entry = module.entry_points.iter().find(|e| e.name == *name)?;
            match source {
                EntryPointError::Function(FunctionError::InvalidReturnType {
                    expression,
                    expected_ty,
                }) => Some(explain_return(
                    module,
                    &entry.function,
                    name,
                    *expression,
                    *expected_ty,
                )),
                EntryPointError::BindingCollision(var) => explain_collision(module, name, *var),
                _ => None,
            }
        }
        ValidationError::Function {
            handle,
            name,
            source:
                FunctionError::InvalidReturnType {
                    expression,
                    expected_ty,
                },
        } => {
            let function = module.functions.try_get(*handle).ok()?;
            Some(explain_return(
                module,
                function,
                name,
                *expression,
                *expected_ty,
            ))
        }
        _ => None,
    }
}
