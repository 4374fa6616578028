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
        Span::new(
            span.start() + self.offset,
            span.start() + length + self.offset,
        )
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
        let mut damping = None;
        let entries = children(pair)
            .filter_map(|entry| {
                if entry.as_rule() == Rule::level_damping {
                    let value = children(entry).next().expect("damping value");
                    damping = Some(self.expr(value));
                    return None;
                }
                let span = self.span(&entry);
                let mut parts = children(entry);
                let name = self.ident(parts.next().expect("entry name"));
                let weight = parts.next().map(|w| self.expr(w));
                Some(LevelEntry { name, weight, span })
            })
            .collect();
        Level {
            entries,
            damping,
            span,
        }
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
        let mut properties = Vec::new();
        for part in children(pair) {
            match part.as_rule() {
                Rule::ident => names.push(self.ident(part)),
                Rule::blend => {
                    blend = Some(self.expr_of_time(children(part).next().expect("time")))
                }
                Rule::position => position = Some(self.position(part)),
                Rule::kw_end | Rule::kw_flight | Rule::kw_walk => {}
                Rule::properties => properties = self.properties(part),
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
            Rule::flight => ActionKind::Flight,
            Rule::walk => ActionKind::Walk(properties),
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
            Rule::expr => self.operator_chain(pair),
            Rule::quantity => self.quantity(pair),
            Rule::string => {
                let literal = self.string(pair);
                Expr {
                    id: ExprId::UNSET,
                    kind: ExprKind::String(literal.value),
                    span,
                }
            }
            Rule::kw_initial => Expr {
                id: ExprId::UNSET,
                kind: ExprKind::Initial,
                span,
            },
            Rule::tuple => Expr {
                id: ExprId::UNSET,
                kind: ExprKind::Tuple(children(pair).map(|p| self.expr(p)).collect()),
                span,
            },
            Rule::list => Expr {
                id: ExprId::UNSET,
                kind: ExprKind::List(children(pair).map(|p| self.expr(p)).collect()),
                span,
            },
            Rule::paren => {
                let inner = self.expr(children(pair).next().expect("parenthesised expression"));
                Expr {
                    id: ExprId::UNSET,
                    kind: ExprKind::Paren(Box::new(inner)),
                    span,
                }
            }
            Rule::path => Expr {
                id: ExprId::UNSET,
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
                    id: ExprId::UNSET,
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

    /// Lowers the flat operand and operator sequence of an `expr` by precedence.
    fn operator_chain(&mut self, pair: P<'_>) -> Expr {
        let span = self.span(&pair);
        let mut sides: Vec<Expr> = Vec::new();
        let mut operands: Vec<Expr> = Vec::new();
        let mut operators: Vec<BinaryOp> = Vec::new();
        let mut sizes: Vec<usize> = Vec::new();
        let mut negations: Vec<usize> = Vec::new();
        let mut current: Option<Expr> = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::neg => negations.push(part.as_span().start() + self.offset),
                Rule::infix | Rule::p_range => {
                    operands.push(negated(current.take(), &mut negations));
                    match part.as_str() {
                        ".." => {
                            sides.push(group_by_precedence(
                                std::mem::take(&mut operands),
                                std::mem::take(&mut operators),
                                std::mem::take(&mut sizes),
                            ));
                        }
                        "x" => sizes.push(operators.len()),
                        "+" => operators.push(BinaryOp::Add),
                        "-" => operators.push(BinaryOp::Sub),
                        "*" => operators.push(BinaryOp::Mul),
                        _ => operators.push(BinaryOp::Div),
                    }
                }
                Rule::field | Rule::call => {
                    let base = current.take().expect("a suffix follows an operand");
                    let end = self.span(&part).end;
                    let suffix_span = Span::new(base.span.start, end);
                    let kind = if part.as_rule() == Rule::field {
                        let name = self.ident(children(part).next().expect("field name"));
                        ExprKind::Field(Box::new(base), name)
                    } else {
                        let arguments = children(part).map(|a| self.argument(a)).collect();
                        ExprKind::Call(Box::new(base), arguments)
                    };
                    current = Some(Expr {
                        id: ExprId::UNSET,
                        kind,
                        span: suffix_span,
                    });
                }
                _ => current = Some(self.expr(part)),
            }
        }
        operands.push(negated(current.take(), &mut negations));
        sides.push(group_by_precedence(operands, operators, sizes));
        if sides.len() == 2 {
            let hi = sides.pop().expect("upper bound");
            let lo = sides.pop().expect("lower bound");
            return Expr {
                id: ExprId::UNSET,
                kind: ExprKind::Range(Box::new(lo), Box::new(hi)),
                span,
            };
        }
        sides.pop().expect("one side")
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
            id: ExprId::UNSET,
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

/// Wraps an operand in the negations written before it (the innermost is the last one).
fn negated(operand: Option<Expr>, negations: &mut Vec<usize>) -> Expr {
    let mut expr = operand.expect("an operand");
    for start in negations.drain(..).rev() {
        let span = Span::new(start, expr.span.end);
        expr = Expr {
            id: ExprId::UNSET,
            kind: ExprKind::Neg(Box::new(expr)),
            span,
        };
    }
    expr
}

/// Groups operands joined by `operators` (and by `x` after the operator indices in `sizes`):
/// `*` and `/` bind tighter than `+` and `-`, which bind tighter than `x`. All are left
/// associative.
fn group_by_precedence(operands: Vec<Expr>, operators: Vec<BinaryOp>, sizes: Vec<usize>) -> Expr {
    let mut parts: Vec<Expr> = Vec::new();
    let mut terms: Vec<(Option<BinaryOp>, Expr)> = Vec::new();
    let mut operands = operands.into_iter();
    let mut current = operands.next().expect("an operand");
    let mut operator_index = 0;
    let mut size_breaks = sizes.into_iter().peekable();
    let mut pending_op: Option<BinaryOp> = None;
    for rhs in operands {
        if size_breaks.peek() == Some(&operator_index) {
            size_breaks.next();
            terms.push((pending_op.take(), current));
            parts.push(fold_terms(std::mem::take(&mut terms)));
            current = rhs;
            continue;
        }
        let op = operators[operator_index];
        operator_index += 1;
        match op {
            BinaryOp::Mul | BinaryOp::Div => current = binary(current, op, rhs),
            BinaryOp::Add | BinaryOp::Sub => {
                terms.push((pending_op.replace(op), current));
                current = rhs;
            }
        }
    }
    terms.push((pending_op, current));
    parts.push(fold_terms(terms));
    if parts.len() == 1 {
        return parts.pop().expect("one part");
    }
    let span = parts[0].span.to(parts[parts.len() - 1].span);
    Expr {
        id: ExprId::UNSET,
        kind: ExprKind::Size(parts),
        span,
    }
}

/// Folds `a + b - c` from the left; each term carries the operator before it.
fn fold_terms(terms: Vec<(Option<BinaryOp>, Expr)>) -> Expr {
    let mut terms = terms.into_iter();
    let (_, mut sum) = terms.next().expect("a term");
    for (op, term) in terms {
        sum = binary(sum, op.unwrap_or(BinaryOp::Add), term);
    }
    sum
}

fn binary(lhs: Expr, op: BinaryOp, rhs: Expr) -> Expr {
    let span = lhs.span.to(rhs.span);
    Expr {
        id: ExprId::UNSET,
        kind: ExprKind::Binary(Box::new(lhs), op, Box::new(rhs)),
        span,
    }
}

#[cfg(test)]
mod tests {
    use crate::ast::{ExprKind, ItemKind};

    /// The structure of the value of `let x = <text>`, fully parenthesised.
    fn shape(text: &str) -> String {
        let parsed = crate::parse(&format!("let x = {text}\n"));
        assert!(parsed.errors.is_empty(), "{text}: {:?}", parsed.errors);
        let ItemKind::Let(binding) = &parsed.piece.items[0].kind else {
            panic!("a let");
        };
        sexpr(&binding.value)
    }

    fn sexpr(expr: &crate::ast::Expr) -> String {
        match &expr.kind {
            ExprKind::Binary(lhs, op, rhs) => {
                format!("({} {} {})", op.symbol(), sexpr(lhs), sexpr(rhs))
            }
            ExprKind::Neg(inner) => format!("(neg {})", sexpr(inner)),
            ExprKind::Range(lo, hi) => format!("(.. {} {})", sexpr(lo), sexpr(hi)),
            ExprKind::Size(parts) => {
                let parts: Vec<String> = parts.iter().map(sexpr).collect();
                format!("(x {})", parts.join(" "))
            }
            ExprKind::Field(base, name) => format!("(. {} {name})", sexpr(base)),
            ExprKind::Call(callee, arguments) => {
                let arguments: Vec<String> = arguments.iter().map(|a| sexpr(&a.value)).collect();
                format!("(call {} {})", sexpr(callee), arguments.join(" "))
            }
            ExprKind::Paren(inner) => format!("[{}]", sexpr(inner)),
            _ => crate::format::expr_text(expr),
        }
    }

    #[test]
    fn operators_group_by_precedence_and_associate_left() {
        assert_eq!(shape("a - b - c"), "(- (- a b) c)");
        assert_eq!(shape("a + b * c / d"), "(+ a (/ (* b c) d))");
        assert_eq!(shape("-a.b * 2 cm"), "(* (neg (. a b)) 2 cm)");
        assert_eq!(
            shape("1 cm + 2 cm x 3 cm .. 4 cm x 5 cm"),
            "(.. (x (+ 1 cm 2 cm) 3 cm) (x 4 cm 5 cm))"
        );
        assert_eq!(shape("- -f(1)(2)"), "(neg (neg (call (call f 1) 2)))");
        assert_eq!(shape("(a + b) * c"), "(* [(+ a b)] c)");
    }

    #[test]
    fn spans_cover_the_operands_and_no_trailing_trivia() {
        let source = "let x = -a * (b + 2 cm)   # c\n";
        let parsed = crate::parse(source);
        let ItemKind::Let(binding) = &parsed.piece.items[0].kind else {
            panic!("a let");
        };
        let span = binding.value.span;
        assert_eq!(&source[span.start..span.end], "-a * (b + 2 cm)");
        assert_eq!(
            &source[parsed.piece.items[0].span.start..parsed.piece.items[0].span.end],
            "let x = -a * (b + 2 cm)"
        );
    }
}
