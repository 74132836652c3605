//! The small language of identity conditions in descriptors: comparisons of parameters with
//! numbers joined by `&&` and `||`, for example `strength == 0 || width <= 0`.

use super::ParamValue;
use std::collections::BTreeMap;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

#[derive(Debug, Clone, PartialEq)]
struct Comparison {
    param: String,
    op: Op,
    value: f64,
}

/// Why a condition does not parse; `term` is the comparison at fault, as written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConditionError {
    #[error("empty comparison")]
    Empty,
    #[error("`{name}` is not a parameter name")]
    NotAParam { term: String, name: String },
    #[error("`{value}` is not a number")]
    NotANumber { term: String, value: String },
    #[error("`{term}` is not a comparison (use ==, !=, <, <=, >, >=)")]
    NotAComparison { term: String },
}

/// A parsed condition: a disjunction of conjunctions of comparisons.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    any: Vec<Vec<Comparison>>,
}

impl Condition {
    pub fn parse(text: &str) -> Result<Condition, ConditionError> {
        let mut any = Vec::new();
        for clause in text.split("||") {
            let mut all = Vec::new();
            for term in clause.split("&&") {
                all.push(parse_comparison(term.trim())?);
            }
            any.push(all);
        }
        Ok(Condition { any })
    }

    /// The parameters the condition reads.
    pub fn params(&self) -> Vec<String> {
        let mut names: Vec<String> = self.any.iter().flatten().map(|c| c.param.clone()).collect();
        names.sort();
        names.dedup();
        names
    }

    /// Evaluates with resolved parameter values; a missing or non-numeric value is false.
    pub fn holds(&self, params: &BTreeMap<String, ParamValue>) -> bool {
        self.any.iter().any(|all| {
            all.iter().all(|c| {
                let Some(v) = params.get(&c.param).and_then(ParamValue::as_f64) else {
                    return false;
                };
                match c.op {
                    Op::Eq => v == c.value,
                    Op::Ne => v != c.value,
                    Op::Lt => v < c.value,
                    Op::Le => v <= c.value,
                    Op::Gt => v > c.value,
                    Op::Ge => v >= c.value,
                }
            })
        })
    }
}

fn parse_comparison(term: &str) -> Result<Comparison, ConditionError> {
    if term.is_empty() {
        return Err(ConditionError::Empty);
    }
    let ops = [
        ("==", Op::Eq),
        ("!=", Op::Ne),
        ("<=", Op::Le),
        (">=", Op::Ge),
        ("<", Op::Lt),
        (">", Op::Gt),
    ];
    for (sym, op) in ops {
        if let Some((lhs, rhs)) = term.split_once(sym) {
            let param = lhs.trim();
            if param.is_empty() || !param.chars().all(|c| c.is_alphanumeric() || c == '_') {
                return Err(ConditionError::NotAParam {
                    term: term.to_string(),
                    name: param.to_string(),
                });
            }
            let rhs = rhs.trim();
            let value = match rhs {
                "true" => 1.0,
                "false" => 0.0,
                _ => rhs.parse::<f64>().map_err(|_| ConditionError::NotANumber {
                    term: term.to_string(),
                    value: rhs.to_string(),
                })?,
            };
            return Ok(Comparison {
                param: param.to_string(),
                op,
                value,
            });
        }
    }
    Err(ConditionError::NotAComparison {
        term: term.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_and_or() {
        let c = Condition::parse("a == 0 || b <= 1 && c > 2").unwrap();
        let mut p = BTreeMap::new();
        p.insert("a".to_string(), ParamValue::Number(1.0));
        p.insert("b".to_string(), ParamValue::Number(0.5));
        p.insert("c".to_string(), ParamValue::Number(3.0));
        assert!(c.holds(&p));
        p.insert("c".to_string(), ParamValue::Number(1.0));
        assert!(!c.holds(&p));
        assert!(Condition::parse("a ~ 3").is_err());
    }

    /// `&&` binds tighter than `||`, as in Rust and C: `a || b && c` is `a || (b && c)` and
    /// `a && b || c` is `(a && b) || c`. In each row the condition holds, and the other grouping
    /// (`(a || b) && c`, `a && (b || c)`) would not: it implies the tighter one, so only rows
    /// where the condition holds can tell the two apart.
    #[test]
    fn and_binds_tighter_than_or() {
        // Each comparison holds when its parameter is 1.
        let rows = [
            ("a == 1 || b == 1 && c == 1", [1.0, 0.0, 0.0]),
            ("a == 1 || b == 1 && c == 1", [1.0, 1.0, 0.0]),
            ("a == 1 && b == 1 || c == 1", [0.0, 0.0, 1.0]),
            ("a == 1 && b == 1 || c == 1", [0.0, 1.0, 1.0]),
        ];
        for (text, [a, b, c]) in rows {
            let (ta, tb, tc) = (a == 1.0, b == 1.0, c == 1.0);
            let other_grouping = if text.starts_with("a == 1 ||") {
                (ta || tb) && tc
            } else {
                ta && (tb || tc)
            };
            assert!(
                !other_grouping,
                "row `{text}` a={a} b={b} c={c} tells nothing"
            );
            let mut p = BTreeMap::new();
            for (name, v) in [("a", a), ("b", b), ("c", c)] {
                p.insert(name.to_string(), ParamValue::Number(v));
            }
            let condition = Condition::parse(text).unwrap();
            assert!(condition.holds(&p), "`{text}` with a={a} b={b} c={c}");
        }
    }

    #[test]
    fn a_refused_condition_names_its_term() {
        assert_eq!(
            Condition::parse("a == 0 || b <= x1"),
            Err(ConditionError::NotANumber {
                term: "b <= x1".to_string(),
                value: "x1".to_string()
            })
        );
        let e = Condition::parse("a == 0 && b ~ 3").expect_err("no operator");
        assert_eq!(
            e.to_string(),
            "`b ~ 3` is not a comparison (use ==, !=, <, <=, >, >=)"
        );
        assert_eq!(Condition::parse("a == 1 ||"), Err(ConditionError::Empty));
    }
}
