//! The standard library for the editor: each module parsed once (declarations with their own
//! spans and doc comments), and written once as a read-only file so that go to definition
//! can open it.

use std::path::PathBuf;
use std::sync::OnceLock;

use sot_lang::ast::{Item, Piece};

/// One parsed module of the standard library.
pub struct StdModule {
    /// The name after `std::`.
    pub name: &'static str,
    /// The source text.
    pub source: &'static str,
    /// The parsed items, with spans into `source`.
    pub piece: Piece,
    /// The module's own doc comment: the `##` lines at the top, before a blank line or `use`.
    pub docs: String,
}

/// Every module, parsed.
pub fn modules() -> &'static [StdModule] {
    static MODULES: OnceLock<Vec<StdModule>> = OnceLock::new();
    MODULES.get_or_init(|| {
        sot_compiler::stdlib::MODULES
            .iter()
            .map(|module| StdModule {
                name: module.name,
                source: module.source,
                piece: sot_lang::parse(module.source).piece,
                docs: module
                    .source
                    .lines()
                    .map_while(|line| line.strip_prefix("##"))
                    .map(|line| line.strip_prefix(' ').unwrap_or(line))
                    .collect::<Vec<_>>()
                    .join("\n"),
            })
            .collect()
    })
}

/// The module `std::name`.
pub fn module(name: &str) -> Option<&'static StdModule> {
    modules().iter().find(|module| module.name == name)
}

/// The module and item that declare `name`, searching every module.
pub fn declaration(name: &str) -> Option<(&'static StdModule, &'static Item)> {
    modules().iter().find_map(|module| {
        module
            .piece
            .items
            .iter()
            .find(|item| item.name().is_some_and(|n| n.name == name))
            .map(|item| (module, item))
    })
}

impl StdModule {
    /// The path of a read-only copy of the module, written on first use into a directory of
    /// the system's temporary directory named by the compiler's version; `None` when it cannot
    /// be written.
    pub fn file(&self) -> Option<PathBuf> {
        let directory =
            std::env::temp_dir().join(format!("sot-stdlib-{}", env!("CARGO_PKG_VERSION")));
        let path = directory.join(format!("{}.sot", self.name));
        if std::fs::read_to_string(&path).ok().as_deref() == Some(self.source) {
            return Some(path);
        }
        std::fs::create_dir_all(&directory).ok()?;
        if let Ok(metadata) = std::fs::metadata(&path) {
            let mut permissions = metadata.permissions();
            #[allow(clippy::permissions_set_readonly_false)]
            permissions.set_readonly(false);
            let _ = std::fs::set_permissions(&path, permissions);
        }
        std::fs::write(&path, self.source).ok()?;
        let mut permissions = std::fs::metadata(&path).ok()?.permissions();
        permissions.set_readonly(true);
        let _ = std::fs::set_permissions(&path, permissions);
        Some(path)
    }
}
