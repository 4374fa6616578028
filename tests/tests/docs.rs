//! The language reference stays true: its first example checks clean, and every other `sot`
//! code block of `docs/language.md` parses.

fn sot_blocks() -> Vec<String> {
    let text = std::fs::read_to_string(sot_tests::workspace_root().join("docs/language.md"))
        .expect("docs/language.md is readable");
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, "```sot") => current = Some(String::new()),
            (Some(_), "```") => blocks.push(current.take().expect("an open block")),
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            (None, _) => {}
        }
    }
    blocks
}

#[test]
fn the_first_example_checks_clean_and_every_block_parses() {
    let blocks = sot_blocks();
    assert!(blocks.len() >= 10, "only {} sot blocks", blocks.len());
    let first = sot_compiler::check_source(&blocks[0]);
    assert!(first.problems.is_empty(), "{:?}", first.problems);
    for block in &blocks {
        let parsed = sot_lang::parse(block);
        assert!(
            parsed.errors.is_empty(),
            "a block does not parse: {:?}\n{block}",
            parsed.errors
        );
    }
}
