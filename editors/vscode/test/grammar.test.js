// The TextMate grammar of the extension, run through the tokenizer VS Code itself uses
// (vscode-textmate with the Oniguruma regular expressions of vscode-oniguruma):
// - every keyword of the language's grammar (`kw_*` rules of lang/src/grammar.pest) is
//   highlighted as a keyword, so a keyword added to the language without the grammar fails here;
// - every piece of examples/ tokenizes, its `##` lines are comments, and its numbers are numbers
//   with their units;
// Run with `npm test` (the Rust test compiler/cli/tests/cli_vscode.rs runs it in CI).
"use strict";
const fs = require("fs");
const path = require("path");
const assert = require("assert");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const root = path.resolve(__dirname, "..", "..", "..");
const grammarPath = path.join(__dirname, "..", "syntaxes", "sot.tmLanguage.json");

async function loadGrammar() {
  const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm")).buffer;
  await oniguruma.loadWASM(wasm);
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scopeName) =>
      scopeName === "source.sot"
        ? vsctm.parseRawGrammar(fs.readFileSync(grammarPath, "utf8"), grammarPath)
        : null,
  });
  return registry.loadGrammar("source.sot");
}

// Tokens of one text as [{text, scopes}], line by line.
function tokenize(grammar, text) {
  const out = [];
  let state = vsctm.INITIAL;
  for (const line of text.split(/\r?\n/)) {
    const result = grammar.tokenizeLine(line, state);
    for (const token of result.tokens) {
      out.push({ text: line.slice(token.startIndex, token.endIndex), scopes: token.scopes, line });
    }
    state = result.ruleStack;
  }
  return out;
}

function languageKeywords() {
  const pest = fs.readFileSync(path.join(root, "lang", "src", "grammar.pest"), "utf8");
  const keywords = [...pest.matchAll(/^kw_\w+\s*=\s*@\{\s*"([a-z_]+)"/gm)].map((m) => m[1]);
  assert(keywords.length >= 25, `found only ${keywords.length} keywords in grammar.pest`);
  return keywords;
}

async function main() {
  const grammar = await loadGrammar();
  let checks = 0;
  for (const keyword of languageKeywords()) {
    // A keyword alone on a line, then followed by a name, as declarations write it.
    for (const text of [keyword, `${keyword} name`]) {
      const token = tokenize(grammar, text).find((t) => t.text === keyword);
      assert(token, `\`${keyword}\` is not a token of \`${text}\``);
      assert(
        token.scopes.some((s) => s.startsWith("keyword.")),
        `\`${keyword}\` in \`${text}\` is not highlighted as a keyword: ${token.scopes.join(" ")}`
      );
      checks += 1;
    }
  }
  const examples = fs.readdirSync(path.join(root, "examples")).filter((f) => f.endsWith(".sot"));
  assert(examples.length >= 5, "the examples");
  for (const file of examples) {
    const text = fs.readFileSync(path.join(root, "examples", file), "utf8");
    const tokens = tokenize(grammar, text);
    for (const token of tokens) {
      if (token.line.trimStart().startsWith("##") && token.text.trim()) {
        assert(
          token.scopes.some((s) => s.startsWith("comment.")),
          `${file}: \`${token.line}\` is not a comment`
        );
      }
    }
    const numbers = tokens.filter((t) => t.scopes.includes("constant.numeric.sot"));
    assert(numbers.length > 0, `${file}: no number highlighted`);
    const units = tokens.filter((t) => t.scopes.includes("keyword.other.unit.sot"));
    assert(
      units.every((t) => /^[A-Za-z]+(\^-?[0-9])?(\/[A-Za-z]+(\^-?[0-9])?)*$/.test(t.text)),
      `${file}: a unit token is not a unit: ${units.map((t) => t.text).join(", ")}`
    );
    checks += 1;
  }
  console.log(`grammar: ${checks} checks passed (${examples.length} examples)`);
}

main().catch((error) => {
  console.error(error.message || error);
  process.exit(1);
});
