//! The pest parser generated from `grammar.pest`.

/// The generated parser; its rules are [`Rule`].
#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
pub(crate) struct SotParser;

/// Whether `rule` is a keyword or punctuation mark that the AST does not keep.
pub(crate) fn is_token(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::kw_use
            | Rule::kw_as
            | Rule::kw_robot
            | Rule::kw_let
            | Rule::kw_frame
            | Rule::kw_contact
            | Rule::kw_task
            | Rule::kw_limit
            | Rule::kw_stack
            | Rule::kw_level
            | Rule::kw_weight
            | Rule::kw_damping
            | Rule::kw_timeline
            | Rule::kw_at
            | Rule::kw_from
            | Rule::kw_to
            | Rule::kw_over
            | Rule::kw_release
            | Rule::kw_insert
            | Rule::kw_remove
            | Rule::kw_move
            | Rule::kw_follows
            | Rule::kw_within
            | Rule::kw_spline
            | Rule::p_eq
            | Rule::p_colon
            | Rule::p_path
            | Rule::p_comma
            | Rule::p_semicolon
            | Rule::p_lbrace
            | Rule::p_rbrace
            | Rule::p_lparen
            | Rule::p_rparen
            | Rule::p_lbracket
            | Rule::p_rbracket
            | Rule::p_dot
            | Rule::p_range
            | Rule::p_quote
            | Rule::EOI
    )
}
