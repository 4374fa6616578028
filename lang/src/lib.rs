//! The `.sot` language front end: source text in, an AST with byte spans and diagnostics out.
