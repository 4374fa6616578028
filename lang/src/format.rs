//! The formatter: prints a parsed piece in canonical style, keeping every comment.
//!
//! Comments are placed at line granularity: a comment that ends a line of the source stays at
//! the end of that line, and any other comment goes on its own line before the next item,
//! property, level or timeline entry. At most one blank line is kept wherever the source had
//! one. A call that would pass the line width puts one argument per line, with a trailing
//! comma, and a long spline one key per line. Formatting a formatted piece gives it back
//! unchanged.

use crate::ast::*;
use crate::comments::Comment;
use crate::parse::parse;
use crate::syntax_error::SyntaxError;

/// Lines longer than this put their `{ ... }` properties, call arguments and spline keys one
/// per line.
const MAX_WIDTH: usize = 100;
/// One level of indentation.
const INDENT: &str = "    ";

/// Formats `source`, or returns its syntax errors (a piece that does not parse is left alone).
pub fn format_source(source: &str) -> Result<String, Vec<SyntaxError>> {
    let parsed = parse(source);
    if !parsed.errors.is_empty() {
        return Err(parsed.errors);
    }
    Ok(format_piece(&parsed.piece, &parsed.comments, source))
}

/// Formats a parsed piece; `comments` and `source` are those given by [`parse`].
pub fn format_piece(piece: &Piece, comments: &[Comment], source: &str) -> String {
    let mut printer = Printer {
        out: String::new(),
        source,
        comments,
        next_comment: 0,
        last_end: 0,
        indent: 0,
    };
    for item in &piece.items {
        printer.item(item);
    }
    printer.comments_before(source.len() + 1);
    if !printer.out.ends_with('\n') && !printer.out.is_empty() {
        printer.out.push('\n');
    }
    printer.out
}

struct Printer<'a> {
    out: String,
    source: &'a str,
    comments: &'a [Comment],
    next_comment: usize,
    /// End of the last source node or comment printed.
    last_end: usize,
    indent: usize,
}

impl Printer<'_> {
    /// Starts a line for the node at source offset `start`: prints the comments before it and
    /// a blank line if the source has one.
    fn begin_line(&mut self, start: usize) {
        self.comments_before(start);
        self.blank_line_before(start);
        self.push_indent();
    }

    fn push_indent(&mut self) {
        for _ in 0..self.indent {
            self.out.push_str(INDENT);
        }
    }

    fn blank_line_before(&mut self, start: usize) {
        if self.out.is_empty() || self.out.ends_with("{\n") || start <= self.last_end {
            return;
        }
        if has_blank_line(&self.source[self.last_end..start]) && !self.out.ends_with("\n\n") {
            self.out.push('\n');
        }
    }

    fn comments_before(&mut self, position: usize) {
        while let Some(comment) = self.comments.get(self.next_comment) {
            if comment.span.start >= position {
                break;
            }
            self.next_comment += 1;
            let trailing = comment.span.start >= self.last_end
                && !self.out.is_empty()
                && !self.source[self.last_end..comment.span.start].contains('\n');
            if trailing && self.out.ends_with('\n') {
                self.out.pop();
                self.out.push_str("  ");
            } else {
                self.blank_line_before(comment.span.start);
                self.push_indent();
            }
            self.out.push_str(comment.text.trim_end());
            self.out.push('\n');
            self.last_end = self.last_end.max(comment.span.end);
        }
    }

    fn end_line(&mut self, end: usize) {
        self.out.push('\n');
        self.last_end = self.last_end.max(end);
    }

    /// Whether a comment starts inside `start..end` of the source.
    fn has_comment_within(&self, start: usize, end: usize) -> bool {
        self.comments[self.next_comment..]
            .iter()
            .any(|comment| comment.span.start >= start && comment.span.start < end)
    }

    fn item(&mut self, item: &Item) {
        self.comments_before(item.span.start);
        self.blank_line_before(item.span.start);
        for doc in &item.docs {
            self.push_indent();
            if doc.is_empty() {
                self.out.push_str("##\n");
            } else {
                self.out.push_str("## ");
                self.out.push_str(doc);
                self.out.push('\n');
            }
        }
        self.push_indent();
        match &item.kind {
            ItemKind::Use(use_item) => {
                let mut line = format!("use {}", path_text(&use_item.path));
                if let Some(names) = &use_item.names {
                    let names: Vec<&str> = names.iter().map(|n| n.name.as_str()).collect();
                    line.push_str(&format!("::{{{}}}", names.join(", ")));
                }
                if let Some(alias) = &use_item.alias {
                    line.push_str(&format!(" as {alias}"));
                }
                self.out.push_str(&line);
                self.end_line(item.span.end);
            }
            ItemKind::Robot(robot) => {
                let head = format!(
                    "robot {} = urdf {}",
                    robot.name,
                    string_text(&robot.urdf.value)
                );
                let has_block = !robot.properties.is_empty();
                self.with_properties(head, &robot.properties, has_block, item.span.end);
            }
            ItemKind::Let(binding) | ItemKind::Frame(binding) => {
                let prefix = format!("{} {} = ", item.keyword(), binding.name);
                let used = self.indent * INDENT.len() + prefix.len();
                let head = format!("{prefix}{}", block_expr(&binding.value, self.indent, used));
                self.out.push_str(&head);
                self.end_line(item.span.end);
            }
            ItemKind::Contact(binding) | ItemKind::Task(binding) => {
                let prefix = format!("{} {} = ", item.keyword(), binding.name);
                let used = self.indent * INDENT.len() + prefix.len();
                let head = format!("{prefix}{}", block_expr(&binding.value, self.indent, used));
                self.with_properties(head, &binding.properties, binding.has_block, item.span.end);
            }
            ItemKind::Limit(limit) => {
                let mut text = format!("limit {} = ", limit.name);
                let indent = self.indent;
                // Each operand may break its calls, counting the columns of the line so far.
                let push = |text: &mut String, expr: &Expr| {
                    let used = indent * INDENT.len() + last_line_width(text);
                    text.push_str(&block_expr(expr, indent, used));
                };
                match &limit.constraint {
                    Constraint::WithinUrdf { feature, .. } => {
                        push(&mut text, feature);
                        text.push_str(" within urdf");
                    }
                    Constraint::Within { feature, range } => {
                        push(&mut text, feature);
                        text.push_str(" within ");
                        push(&mut text, range);
                    }
                    Constraint::Compare { first, rest } => {
                        push(&mut text, first);
                        for (comparison, operand) in rest {
                            let symbol = match comparison {
                                Comparison::AtMost => "<=",
                                Comparison::AtLeast => ">=",
                            };
                            text.push_str(&format!(" {symbol} "));
                            push(&mut text, operand);
                        }
                    }
                }
                self.out.push_str(&text);
                self.end_line(item.span.end);
            }
            ItemKind::Stack(stack) => {
                self.out.push_str(&format!("stack {} {{\n", stack.name));
                self.last_end = stack.name.span.end;
                self.indent += 1;
                for level in &stack.levels {
                    self.begin_line(level.span.start);
                    let entries: Vec<String> = level
                        .entries
                        .iter()
                        .map(|entry| match &entry.weight {
                            Some(weight) => format!("{} weight {}", entry.name, expr_text(weight)),
                            None => entry.name.to_string(),
                        })
                        .collect();
                    self.out.push_str(&format!("level {}", entries.join(", ")));
                    if let Some(damping) = &level.damping {
                        self.out
                            .push_str(&format!(" damping {}", expr_text(damping)));
                    }
                    self.end_line(level.span.end);
                }
                self.close_block(item.span.end);
            }
            ItemKind::Timeline(timeline) => {
                self.out.push_str("timeline {\n");
                self.last_end = item.span.start + "timeline".len();
                self.indent += 1;
                for entry in &timeline.entries {
                    self.begin_line(entry.span.start);
                    let when = match &entry.when {
                        When::At(time) => format!("at {}", expr_text(time)),
                        When::During(from, to) => {
                            format!("from {} to {}", expr_text(from), expr_text(to))
                        }
                    };
                    self.entry(&when, &entry.actions);
                    self.end_line(entry.span.end);
                }
                self.close_block(item.span.end);
            }
        }
    }

    /// Prints a timeline entry after its `at ...` or `from ... to ...`: on one line when it
    /// fits, else one action per line, with long splines one key per line.
    fn entry(&mut self, when: &str, actions: &[Action]) {
        let inline: Vec<String> = actions.iter().map(action_text).collect();
        let line = format!("{when}: {}", inline.join("; "));
        if self.indent * INDENT.len() + line.chars().count() <= MAX_WIDTH {
            self.out.push_str(&line);
            return;
        }
        if actions.len() == 1 {
            let used = self.indent * INDENT.len() + when.len() + 2;
            let text = action_block(&actions[0], self.indent, used);
            self.out.push_str(&format!("{when}: {text}"));
            return;
        }
        self.out.push_str(when);
        self.out.push(':');
        for (index, action) in actions.iter().enumerate() {
            self.out.push('\n');
            self.indent += 1;
            self.push_indent();
            let text = action_block(action, self.indent, self.indent * INDENT.len());
            self.indent -= 1;
            self.out.push_str(&text);
            if index + 1 < actions.len() {
                self.out.push(';');
            }
        }
    }

    fn close_block(&mut self, item_end: usize) {
        self.comments_before(item_end.saturating_sub(1));
        self.indent -= 1;
        self.push_indent();
        self.out.push('}');
        self.end_line(item_end);
    }

    /// Prints `head` followed by its properties, inline when short and free of comments.
    fn with_properties(
        &mut self,
        head: String,
        properties: &[Property],
        has_block: bool,
        end: usize,
    ) {
        if !has_block {
            self.out.push_str(&head);
            self.end_line(end);
            return;
        }
        let texts: Vec<String> = properties
            .iter()
            .map(|property| format!("{}: {}", property.key, expr_text(&property.value)))
            .collect();
        let block_start = properties
            .first()
            .map_or(end, |property| property.span.start);
        let inline = if texts.is_empty() {
            format!("{head} {{}}")
        } else {
            format!("{head} {{ {} }}", texts.join(", "))
        };
        let width = self.indent * INDENT.len() + inline.chars().count();
        if texts.is_empty() || (width <= MAX_WIDTH && !self.has_comment_within(block_start, end)) {
            self.out.push_str(&inline);
            self.end_line(end);
            return;
        }
        self.out.push_str(&head);
        self.out.push_str(" {\n");
        self.indent += 1;
        for property in properties {
            self.begin_line(property.span.start);
            let used = self.indent * INDENT.len() + property.key.name.len() + 2;
            let value = block_expr(&property.value, self.indent, used);
            self.out.push_str(&format!("{}: {value}", property.key));
            self.out.push(',');
            self.end_line(property.span.end);
        }
        self.close_block(end);
    }
}

/// Whether `gap` (text between two nodes) holds a line with only whitespace.
fn has_blank_line(gap: &str) -> bool {
    let lines: Vec<&str> = gap.split('\n').collect();
    lines.len() > 2
        && lines[1..lines.len() - 1]
            .iter()
            .any(|line| line.trim().is_empty())
}

fn path_text(path: &[crate::span::Ident]) -> String {
    let names: Vec<&str> = path.iter().map(|ident| ident.name.as_str()).collect();
    names.join("::")
}

fn string_text(value: &str) -> String {
    let mut out = String::with_capacity(value.len() + 2);
    out.push('"');
    for c in value.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            other => out.push(other),
        }
    }
    out.push('"');
    out
}

fn action_text(action: &Action) -> String {
    let names = |names: &[crate::span::Ident]| {
        let names: Vec<&str> = names.iter().map(|n| n.name.as_str()).collect();
        names.join(", ")
    };
    let mut text = match &action.kind {
        ActionKind::MakeContact(contacts) => format!("contact {}", names(contacts)),
        ActionKind::Release(contacts) => format!("release {}", names(contacts)),
        ActionKind::Insert { task, position } => match position {
            Some(position) => format!("insert {task} {}", position_text(position)),
            None => format!("insert {task}"),
        },
        ActionKind::Remove(task) => format!("remove {task}"),
        ActionKind::Move { task, position } => format!("move {task} {}", position_text(position)),
        ActionKind::Follow { task, reference } => {
            format!("{task} follows {}", expr_text(reference))
        }
        ActionKind::SwitchStack(stack) => format!("stack {stack}"),
        ActionKind::End => "end".to_string(),
        ActionKind::Flight => "flight".to_string(),
        ActionKind::Walk(properties) => {
            let texts: Vec<String> = properties
                .iter()
                .map(|property| format!("{}: {}", property.key, expr_text(&property.value)))
                .collect();
            format!("walk {{ {} }}", texts.join(", "))
        }
    };
    if let Some(blend) = &action.blend {
        text.push_str(&format!(" over {}", expr_text(blend)));
    }
    text
}

/// An action, with a long spline reference one key per line at `indent`, and a long walk one
/// property per line.
fn action_block(action: &Action, indent: usize, used: usize) -> String {
    if let ActionKind::Walk(properties) = &action.kind {
        let inline = action_text(action);
        if used + inline.chars().count() <= MAX_WIDTH || properties.is_empty() {
            return inline;
        }
        let mut text = "walk {\n".to_string();
        let inner = (indent + 1) * INDENT.len();
        for property in properties {
            for _ in 0..=indent {
                text.push_str(INDENT);
            }
            let key = format!("{}: ", property.key);
            text.push_str(&key);
            text.push_str(&block_expr(&property.value, indent + 1, inner + key.len()));
            text.push_str(",\n");
        }
        for _ in 0..indent {
            text.push_str(INDENT);
        }
        text.push('}');
        return text;
    }
    let ActionKind::Follow { task, reference } = &action.kind else {
        return action_text(action);
    };
    let prefix = format!("{task} follows ");
    let mut text = format!(
        "{prefix}{}",
        block_expr(reference, indent, used + prefix.len())
    );
    if let Some(blend) = &action.blend {
        text.push_str(&format!(" over {}", expr_text(blend)));
    }
    text
}

/// The width of the last line of `text`, in characters.
fn last_line_width(text: &str) -> usize {
    text.rsplit('\n').next().unwrap_or("").chars().count()
}

/// An expression on one line when it fits after `used` columns of a line indented by
/// `indent`. Otherwise a call gets one argument per line and a spline one key per line, each
/// indented one level deeper than `indent` and itself broken when it does not fit; the left
/// operand of a binary operator, or of a range, is broken before the right one.
fn block_expr(expr: &Expr, indent: usize, used: usize) -> String {
    let inline = expr_text(expr);
    // A spline keeps one column of margin, as it always has.
    let width = match expr.kind {
        ExprKind::Spline { .. } => MAX_WIDTH - 1,
        _ => MAX_WIDTH,
    };
    if used + inline.chars().count() <= width {
        return inline;
    }
    match &expr.kind {
        ExprKind::Call(callee, arguments) if !arguments.is_empty() => {
            let mut text = format!("{}(\n", expr_text(callee));
            let inner = (indent + 1) * INDENT.len();
            for argument in arguments {
                for _ in 0..=indent {
                    text.push_str(INDENT);
                }
                let name = argument
                    .name
                    .as_ref()
                    .map_or(String::new(), |name| format!("{name}: "));
                text.push_str(&name);
                text.push_str(&block_expr(&argument.value, indent + 1, inner + name.len()));
                text.push_str(",\n");
            }
            for _ in 0..indent {
                text.push_str(INDENT);
            }
            text.push(')');
            text
        }
        ExprKind::Binary(lhs, op, rhs) => {
            let mut text = block_expr(lhs, indent, used);
            text.push_str(&format!(" {} ", op.symbol()));
            let column = if text.contains('\n') {
                indent * INDENT.len() + last_line_width(&text)
            } else {
                used + last_line_width(&text)
            };
            text.push_str(&block_expr(rhs, indent, column));
            text
        }
        ExprKind::Spline { .. } => spline_block(expr, indent),
        _ => inline,
    }
}

/// A spline with one key per line, indented one level deeper than `indent`.
fn spline_block(expr: &Expr, indent: usize) -> String {
    let inline = expr_text(expr);
    let ExprKind::Spline {
        interpolation,
        keys,
    } = &expr.kind
    else {
        return inline;
    };
    if keys.is_empty() {
        return inline;
    }
    let mut text = String::from("spline");
    if let Some(kind) = interpolation {
        text.push(' ');
        text.push_str(&kind.name);
    }
    text.push_str(" {\n");
    for key in keys {
        for _ in 0..=indent {
            text.push_str(INDENT);
        }
        text.push_str(&format!(
            "{}: {},\n",
            expr_text(&key.time),
            expr_text(&key.value)
        ));
    }
    for _ in 0..indent {
        text.push_str(INDENT);
    }
    text.push('}');
    text
}

fn position_text(position: &Position) -> String {
    match position {
        Position::Before(task) => format!("before {task}"),
        Position::After(task) => format!("after {task}"),
        Position::With(task) => format!("with {task}"),
        Position::AtLevel(index) => format!("at level {}", expr_text(index)),
    }
}

/// Prints an expression on one line.
pub fn expr_text(expr: &Expr) -> String {
    let list = |items: &[Expr]| {
        let items: Vec<String> = items.iter().map(expr_text).collect();
        items.join(", ")
    };
    match &expr.kind {
        ExprKind::Quantity { text, unit, .. } => match unit {
            Some(unit) => format!("{text} {}", unit.text),
            None => text.clone(),
        },
        ExprKind::String(value) => string_text(value),
        ExprKind::Path(path) => path_text(path),
        ExprKind::Initial => "initial".to_string(),
        ExprKind::Field(base, name) => format!("{}.{name}", expr_text(base)),
        ExprKind::Call(callee, arguments) => {
            let arguments: Vec<String> = arguments
                .iter()
                .map(|argument| match &argument.name {
                    Some(name) => format!("{name}: {}", expr_text(&argument.value)),
                    None => expr_text(&argument.value),
                })
                .collect();
            format!("{}({})", expr_text(callee), arguments.join(", "))
        }
        ExprKind::Tuple(items) => format!("({})", list(items)),
        ExprKind::List(items) => format!("[{}]", list(items)),
        ExprKind::Paren(inner) => format!("({})", expr_text(inner)),
        ExprKind::Neg(inner) => format!("-{}", expr_text(inner)),
        ExprKind::Binary(lhs, op, rhs) => {
            format!("{} {} {}", expr_text(lhs), op.symbol(), expr_text(rhs))
        }
        ExprKind::Range(lo, hi) => format!("{} .. {}", expr_text(lo), expr_text(hi)),
        ExprKind::Size(parts) => {
            let parts: Vec<String> = parts.iter().map(expr_text).collect();
            parts.join(" x ")
        }
        ExprKind::Spline {
            interpolation,
            keys,
        } => {
            let kind = interpolation
                .as_ref()
                .map_or(String::new(), |kind| format!(" {kind}"));
            if keys.is_empty() {
                return format!("spline{kind} {{}}");
            }
            let keys: Vec<String> = keys
                .iter()
                .map(|key| format!("{}: {}", expr_text(&key.time), expr_text(&key.value)))
                .collect();
            format!("spline{kind} {{ {} }}", keys.join(", "))
        }
    }
}
