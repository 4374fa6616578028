//! Lowering of pest's parse tree to the AST, with spans and unit checks.

use pest::iterators::Pair;

use crate::ast::*;
use crate::parser::{is_token, Rule};
use crate::span::{Ident, Span};
use crate::syntax_error::SyntaxError;
use crate::units::parse_unit;

/// Builds AST nodes from pairs parsed from the text starting at byte `offset`.
pub(crate) struct Lowerer {
    /// Byte offset of the parsed text in the whole source.
    pub offset: usize,
    /// Errors found while lowering (unknown units, huge numbers).
    pub errors: Vec<SyntaxError>,
}

type P<'i> = Pair<'i, Rule>;

/// The children of `pair` that the AST keeps.
fn children(pair: P<'_>) -> impl Iterator<Item = P<'_>> {
    pair.into_inner().filter(|child| !is_token(child.as_rule()))
}

impl Lowerer {
    /// The span of `pair` without the whitespace and comments that pest leaves at its end.
    fn span(&self, pair: &P<'_>) -> Span {
        let span = pair.as_span();
        let length = trimmed_length(pair.as_str());
        Span::new(span.start() + self.offset, span.start() + length + self.offset)
    }

    fn ident(&self, pair: P<'_>) -> Ident {
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(&pair),
        }
    }

    /// Lowers one top-level item.
    pub fn item(&mut self, pair: P<'_>) -> Item {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let kind = match rule {
            Rule::use_item => ItemKind::Use(self.use_item(pair)),
            Rule::robot_item => {
                let mut parts = children(pair).filter(|part| part.as_rule() != Rule::kw_urdf);
                let name = self.ident(parts.next().expect("robot name"));
                let urdf = self.string(parts.next().expect("robot urdf"));
                let properties = parts.next().map(|p| self.properties(p)).unwrap_or_default();
                ItemKind::Robot(RobotItem {
                    name,
                    urdf,
                    properties,
                })
            }
            Rule::let_item => ItemKind::Let(self.binding(pair)),
            Rule::frame_item => ItemKind::Frame(self.binding(pair)),
            Rule::contact_item => ItemKind::Contact(self.binding(pair)),
            Rule::task_item => ItemKind::Task(self.binding(pair)),
            Rule::limit_item => ItemKind::Limit(self.limit(pair)),
            Rule::stack_item => {
                let mut parts = children(pair);
                let name = self.ident(parts.next().expect("stack name"));
                let levels = parts.map(|level| self.level(level)).collect();
                ItemKind::Stack(StackItem { name, levels })
            }
            Rule::timeline_item => ItemKind::Timeline(TimelineItem {
                entries: children(pair).map(|entry| self.entry(entry)).collect(),
            }),
            other => unreachable!("not an item rule: {other:?}"),
        };
        Item {
            docs: Vec::new(),
            kind,
            span,
        }
    }

    fn use_item(&mut self, pair: P<'_>) -> UseItem {
        let mut path = Vec::new();
        let mut names = None;
        let mut alias = None;
        let mut seen_as = false;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::ident if seen_as => alias = Some(self.ident(part)),
                Rule::ident => path.push(self.ident(part)),
                Rule::use_list => names = Some(children(part).map(|p| self.ident(p)).collect()),
                Rule::kw_as => seen_as = true,
                _ => {}
            }
        }
        UseItem { path, names, alias }
    }

    fn binding(&mut self, pair: P<'_>) -> Binding {
        let mut parts = children(pair);
        let name = self.ident(parts.next().expect("binding name"));
        let value = self.expr(parts.next().expect("binding value"));
        let block = parts.next();
        let has_block = block.is_some();
        let properties = block.map(|p| self.properties(p)).unwrap_or_default();
        Binding {
            name,
            value,
            properties,
            has_block,
        }
    }

    fn properties(&mut self, pair: P<'_>) -> Vec<Property> {
        children(pair)
            .map(|property| {
                let span = self.span(&property);
                let mut parts = children(property);
                let key = self.ident(parts.next().expect("property key"));
                let value = self.expr(parts.next().expect("property value"));
                Property { key, value, span }
            })
            .collect()
    }

    fn limit(&mut self, pair: P<'_>) -> LimitItem {
        let mut parts = children(pair);
        let name = self.ident(parts.next().expect("limit name"));
        let constraint_pair = parts.next().expect("limit constraint");
        let constraint = match constraint_pair.as_rule() {
            Rule::within_constraint => {
                let mut parts = children(constraint_pair);
                let feature = self.expr(parts.next().expect("bounded feature"));
                let bounds = parts.next().expect("bounds");
                if bounds.as_rule() == Rule::kw_urdf {
                    Constraint::WithinUrdf {
                        feature,
                        urdf_span: self.span(&bounds),
                    }
                } else {
                    Constraint::Within {
                        feature,
                        range: self.expr(bounds),
                    }
                }
            }
            _ => {
                let mut parts = children(constraint_pair);
                let first = self.expr(parts.next().expect("first operand"));
                let mut rest = Vec::new();
                while let (Some(op), Some(operand)) = (parts.next(), parts.next()) {
                    let comparison = if op.as_str() == "<=" {
                        Comparison::AtMost
                    } else {
                        Comparison::AtLeast
                    };
                    rest.push((comparison, self.expr(operand)));
                }
                Constraint::Compare { first, rest }
            }
        };
        LimitItem { name, constraint }
    }

    fn level(&mut self, pair: P<'_>) -> Level {
        let span = self.span(&pair);
        let entries = children(pair)
            .map(|entry| {
                let span = self.span(&entry);
                let mut parts = children(entry);
                let name = self.ident(parts.next().expect("entry name"));
                let weight = parts.next().map(|w| self.expr(w));
                LevelEntry { name, weight, span }
            })
            .collect();
        Level { entries, span }
    }

    fn entry(&mut self, pair: P<'_>) -> Entry {
        let span = self.span(&pair);
        let during = pair.as_rule() == Rule::during_entry;
        let mut parts = children(pair).peekable();
        let first = self.expr_of_time(parts.next().expect("entry time"));
        let when = if during {
            let second = self.expr_of_time(parts.next().expect("entry end"));
            When::During(first, second)
        } else {
            When::At(first)
        };
        let actions = parts.map(|action| self.action(action)).collect();
        Entry {
            when,
            actions,
            span,
        }
    }

    fn expr_of_time(&mut self, pair: P<'_>) -> Expr {
        self.expr(children(pair).next().expect("time expression"))
    }

    fn action(&mut self, pair: P<'_>) -> Action {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut blend = None;
        let mut names = Vec::new();
        let mut position = None;
        let mut reference = None;
        for part in children(pair) {
            match part.as_rule() {
                Rule::ident => names.push(self.ident(part)),
                Rule::blend => blend = Some(self.expr_of_time(children(part).next().expect("time"))),
                Rule::position => position = Some(self.position(part)),
                Rule::kw_end => {}
                _ => reference = Some(self.expr(part)),
            }
        }
        let first = || names.first().cloned().expect("action target");
        let kind = match rule {
            Rule::make_contact => ActionKind::MakeContact(names.clone()),
            Rule::release => ActionKind::Release(names.clone()),
            Rule::insert => ActionKind::Insert {
                task: first(),
                position,
            },
            Rule::remove => ActionKind::Remove(first()),
            Rule::move_task => ActionKind::Move {
                task: first(),
                position: position.expect("move position"),
            },
            Rule::follow => ActionKind::Follow {
                task: first(),
                reference: reference.expect("follow reference"),
            },
            Rule::switch_stack => ActionKind::SwitchStack(first()),
            _ => ActionKind::End,
        };
        Action { kind, blend, span }
    }

    fn position(&mut self, pair: P<'_>) -> Position {
        let mut parts = pair.into_inner();
        let keyword = parts.next().expect("position keyword");
        match keyword.as_rule() {
            Rule::kw_before => Position::Before(self.ident(parts.next().expect("name"))),
            Rule::kw_after => Position::After(self.ident(parts.next().expect("name"))),
            Rule::kw_with => Position::With(self.ident(parts.next().expect("name"))),
            _ => {
                let index = parts
                    .find(|part| part.as_rule() == Rule::expr)
                    .expect("level index");
                Position::AtLevel(self.expr(index))
            }
        }
    }

    fn string(&mut self, pair: P<'_>) -> StringLit {
        let span = self.span(&pair);
        let raw = pair
            .into_inner()
            .find(|part| part.as_rule() == Rule::string_text)
            .map_or("", |part| part.as_str());
        StringLit {
            value: unescape(raw),
            span,
        }
    }

    /// Lowers an expression rule of any precedence level.
    pub fn expr(&mut self, pair: P<'_>) -> Expr {
        let span = self.span(&pair);
        match pair.as_rule() {
            Rule::expr => {
                let mut parts = children(pair);
                let lo = self.expr(parts.next().expect("operand"));
                match parts.next() {
                    Some(hi) => Expr {
                        kind: ExprKind::Range(Box::new(lo), Box::new(self.expr(hi))),
                        span,
                    },
                    None => lo,
                }
            }
            Rule::size => {
                let mut parts: Vec<Expr> = children(pair).map(|p| self.expr(p)).collect();
                if parts.len() == 1 {
                    parts.pop().expect("one operand")
                } else {
                    Expr {
                        kind: ExprKind::Size(parts),
                        span,
                    }
                }
            }
            Rule::sum | Rule::product => {
                let mut parts = children(pair);
                let mut lhs = self.expr(parts.next().expect("operand"));
                while let (Some(op), Some(rhs)) = (parts.next(), parts.next()) {
                    let op = match op.as_str() {
                        "+" => BinaryOp::Add,
                        "-" => BinaryOp::Sub,
                        "*" => BinaryOp::Mul,
                        _ => BinaryOp::Div,
                    };
                    let rhs = self.expr(rhs);
                    let span = lhs.span.to(rhs.span);
                    lhs = Expr {
                        kind: ExprKind::Binary(Box::new(lhs), op, Box::new(rhs)),
                        span,
                    };
                }
                lhs
            }
            Rule::unary => {
                let mut negations = Vec::new();
                let mut operand = None;
                for part in children(pair) {
                    if part.as_rule() == Rule::neg {
                        negations.push(self.span(&part).start);
                    } else {
                        operand = Some(self.expr(part));
                    }
                }
                let mut expr = operand.expect("unary operand");
                for start in negations.into_iter().rev() {
                    let span = Span::new(start, expr.span.end);
                    expr = Expr {
                        kind: ExprKind::Neg(Box::new(expr)),
                        span,
                    };
                }
                expr
            }
            Rule::postfix => {
                let mut parts = children(pair);
                let mut expr = self.expr(parts.next().expect("primary"));
                for suffix in parts {
                    let end = self.span(&suffix).end;
                    let span = Span::new(expr.span.start, end);
                    let kind = if suffix.as_rule() == Rule::field {
                        let name = self.ident(children(suffix).next().expect("field name"));
                        ExprKind::Field(Box::new(expr), name)
                    } else {
                        let arguments = children(suffix).map(|a| self.argument(a)).collect();
                        ExprKind::Call(Box::new(expr), arguments)
                    };
                    expr = Expr { kind, span };
                }
                expr
            }
            Rule::quantity => self.quantity(pair),
            Rule::string => {
                let literal = self.string(pair);
                Expr {
                    kind: ExprKind::String(literal.value),
                    span,
                }
            }
            Rule::kw_initial => Expr {
                kind: ExprKind::Initial,
                span,
            },
            Rule::tuple => Expr {
                kind: ExprKind::Tuple(children(pair).map(|p| self.expr(p)).collect()),
                span,
            },
            Rule::list => Expr {
                kind: ExprKind::List(children(pair).map(|p| self.expr(p)).collect()),
                span,
            },
            Rule::paren => {
                let inner = self.expr(children(pair).next().expect("parenthesised expression"));
                Expr {
                    kind: ExprKind::Paren(Box::new(inner)),
                    span,
                }
            }
            Rule::path => Expr {
                kind: ExprKind::Path(children(pair).map(|p| self.ident(p)).collect()),
                span,
            },
            Rule::spline => {
                let mut interpolation = None;
                let mut keys = Vec::new();
                for part in children(pair) {
                    if part.as_rule() == Rule::ident {
                        interpolation = Some(self.ident(part));
                    } else {
                        let mut key = children(part);
                        let time = self.expr_of_time(key.next().expect("key time"));
                        let value = self.expr(key.next().expect("key value"));
                        keys.push(Keyframe { time, value });
                    }
                }
                Expr {
                    kind: ExprKind::Spline {
                        interpolation,
                        keys,
                    },
                    span,
                }
            }
            other => unreachable!("not an expression rule: {other:?}"),
        }
    }

    fn argument(&mut self, pair: P<'_>) -> Argument {
        let mut parts: Vec<P<'_>> = children(pair).collect();
        let value = self.expr(parts.pop().expect("argument value"));
        let name = parts.pop().map(|name| self.ident(name));
        Argument { name, value }
    }

    fn quantity(&mut self, pair: P<'_>) -> Expr {
        let span = self.span(&pair);
        let mut number_text = "";
        let mut unit = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::number => number_text = part.as_str(),
                Rule::unit => {
                    let unit_span = self.span(&part);
                    match parse_unit(part.as_str(), unit_span) {
                        Ok(parsed) => unit = Some(parsed),
                        Err(unknown) => {
                            let start = unit_span.start + unknown.offset;
                            let error = SyntaxError::unknown_unit(
                                &unknown.symbol,
                                Span::new(start, start + unknown.symbol.len()),
                            );
                            self.errors.push(error);
                        }
                    }
                }
                _ => {}
            }
        }
        let value: f64 = number_text.parse().unwrap_or(f64::INFINITY);
        if !value.is_finite() {
            self.errors.push(SyntaxError::NumberTooLarge {
                text: number_text.to_string(),
                span,
            });
        }
        Expr {
            kind: ExprKind::Quantity {
                text: number_text.to_string(),
                value,
                unit,
            },
            span,
        }
    }
}

/// Resolves the escapes `\"`, `\\`, `\n` and `\t` of a string literal.
fn unescape(raw: &str) -> String {
    let mut out = String::with_capacity(raw.len());
    let mut chars = raw.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some(other) => out.push(other),
                None => {}
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The length of `text` without trailing whitespace and trailing `#` comments.
fn trimmed_length(text: &str) -> usize {
    let mut end = text.trim_end().len();
    loop {
        let line_start = text[..end].rfind('\n').map_or(0, |index| index + 1);
        match comment_start(&text[line_start..end]) {
            Some(offset) => end = text[..line_start + offset].trim_end().len(),
            None => return end,
        }
    }
}

/// The offset of the `#` that starts a comment in `line`, outside string literals.
fn comment_start(line: &str) -> Option<usize> {
    let mut in_string = false;
    let mut escaped = false;
    for (index, c) in line.char_indices() {
        match c {
            _ if escaped => escaped = false,
            '\\' if in_string => escaped = true,
            '"' => in_string = !in_string,
            '#' if !in_string => return Some(index),
            _ => {}
        }
    }
    None
}
