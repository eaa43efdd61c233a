//! The modules of one crate and which of them depend on which, read from the source text.
//!
//! [`read_crate`] follows the `mod` declarations from the crate's root file (file modules, with
//! `#[path]`, and inline `mod name { .. }` blocks) and notes, per module, the items it declares
//! at its top level, its `use` declarations and every path in its code that begins with
//! `crate`, `$crate`, `self`, `super` or the name of one of its child modules.
//! [`Crate::dependencies`] resolves each such path to the module that holds the item it names:
//! down the module tree as far as its segments are modules, then, when the module there does not
//! declare the name itself, through that module's own `use` of it (a re-export: `crate::Error`
//! where the root says `pub use error::Error` names the `error` module) or its glob imports. A
//! path that ends at a module names that module (`use super::*` names the parent). A module
//! depends on every module other than itself that one of its paths names; declaring `mod child`
//! is no dependency. [`cycles`] finds the circles in that graph.

use super::tokens::{tokens, Kind, Token};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Path, PathBuf};

/// A `use` leaf: the path it imports and the name it gives (`None`: a glob).
#[derive(Debug, Clone)]
struct Use {
    segments: Vec<String>,
    name: Option<String>,
}

/// A path written in a module's code or `use` declarations, where.
#[derive(Debug, Clone)]
struct Reference {
    segments: Vec<String>,
    line: usize,
}

#[derive(Debug, Default)]
struct Module {
    name: String,
    parent: Option<usize>,
    children: BTreeMap<String, usize>,
    file: PathBuf,
    /// What it declares at its top level (types, functions, constants, macros, modules).
    items: BTreeSet<String>,
    /// Its top-level `use` declarations, through which a path may pass on to another module.
    imports: Vec<Use>,
    references: Vec<Reference>,
}

/// One crate's module tree.
#[derive(Debug, Default)]
pub struct Crate {
    modules: Vec<Module>,
    /// The files a `mod` declaration names that are not there (a sign the reading went wrong).
    pub missing: Vec<String>,
}

/// A module naming another: where, and the path that does it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Evidence {
    pub file: PathBuf,
    pub line: usize,
    pub path: String,
}

/// Which module depends on which (by name, `crate`, `crate::a::b`), each with the first
/// place that shows it.
pub type Graph = BTreeMap<String, BTreeMap<String, Evidence>>;

/// The item keywords whose next identifier a module declares.
const ITEM_KEYWORDS: &[&str] = &[
    "struct", "enum", "union", "trait", "type", "fn", "const", "static", "mod",
];

/// The module tree of the crate whose root file is `root`; `read` gives a file's text (`None`:
/// no such file), every path relative to the same folder.
pub fn read_crate(root: &Path, read: &dyn Fn(&Path) -> Option<String>) -> Crate {
    let mut krate = Crate::default();
    let Some(text) = read(root) else {
        krate.missing.push(root.display().to_string());
        return krate;
    };
    krate.modules.push(Module {
        name: "crate".into(),
        file: root.to_path_buf(),
        ..Module::default()
    });
    let dir = root.parent().unwrap_or(Path::new("")).to_path_buf();
    krate.parse(0, &tokens(&text), &dir, read);
    krate
}

/// `path` with its `.` and `..` components worked out (`src/bin/../child` is `src/child`).
fn lexical(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// The attribute (`#[..]` or `#![..]`) at `t[i]`, if one starts there: the index past it, and
/// the file it names when it is `#[path = ".."]`.
fn attribute(t: &[Token], i: usize) -> Option<(usize, Option<String>)> {
    if !t[i].is("#") {
        return None;
    }
    let open = i + 1 + usize::from(t.get(i + 1).is_some_and(|t| t.is("!")));
    if !t.get(open)?.is("[") {
        return None;
    }
    let mut depth = 0usize;
    let close = (open..t.len())
        .find(|&j| {
            if t[j].is("[") {
                depth += 1;
            } else if t[j].is("]") {
                depth -= 1;
            }
            depth == 0
        })
        .unwrap_or(t.len());
    let path = match &t[open + 1..close] {
        [p, eq, value] if p.is("path") && eq.is("=") && value.kind == Kind::Str => {
            Some(value.text.clone())
        }
        _ => None,
    };
    Some((close + 1, path))
}

/// The path that begins at `t[i]` (identifiers joined by `::`, up to generics, a group or a
/// glob) and the index past it.
fn path_at(t: &[Token], i: usize) -> (Vec<String>, usize) {
    let mut segments = vec![t[i].text.clone()];
    let mut j = i + 1;
    while t.get(j).is_some_and(|t| t.is("::")) {
        match t.get(j + 1).and_then(Token::ident) {
            Some(next) => segments.push(next.to_string()),
            None => break,
        }
        j += 2;
    }
    (segments, j)
}

/// The file of `mod name;` declared in `file`, whose file modules are in `dir`, and the folder
/// of its own file modules: as `#[path]` says (relative to `file`'s folder, the module's file
/// modules beside it), else `dir/name.rs` (its modules in `dir/name/`) or `dir/name/mod.rs`.
fn module_file(
    file: &Path,
    dir: &Path,
    name: &str,
    path_attribute: Option<String>,
    read: &dyn Fn(&Path) -> Option<String>,
) -> (PathBuf, PathBuf) {
    if let Some(p) = path_attribute {
        let f = lexical(&file.parent().unwrap_or(Path::new("")).join(p));
        let d = f.parent().unwrap_or(Path::new("")).to_path_buf();
        return (f, d);
    }
    let flat = dir.join(format!("{name}.rs"));
    if read(&flat).is_some() {
        (flat, dir.join(name))
    } else {
        (dir.join(name).join("mod.rs"), dir.join(name))
    }
}

/// The index of the `}` that closes the `{` at `open`.
fn closing(t: &[Token], open: usize) -> usize {
    let mut depth = 0usize;
    for (j, token) in t.iter().enumerate().skip(open) {
        if token.is("{") {
            depth += 1;
        } else if token.is("}") {
            depth -= 1;
            if depth == 0 {
                return j;
            }
        }
    }
    t.len()
}

/// The leaves of the use tree at `t[*i..]`, each with `prefix` before it; `*i` ends past it.
fn use_tree(t: &[Token], i: &mut usize, mut prefix: Vec<String>, out: &mut Vec<Use>) {
    while let Some(token) = t.get(*i) {
        if token.is("{") {
            *i += 1;
            while t.get(*i).is_some_and(|t| !t.is("}")) {
                use_tree(t, i, prefix.clone(), out);
                if t.get(*i).is_some_and(|t| t.is(",")) {
                    *i += 1;
                }
            }
            *i += 1;
            return;
        } else if token.is("*") {
            *i += 1;
            out.push(Use {
                segments: prefix,
                name: None,
            });
            return;
        } else if token.is("::") {
            // A leading `::`: a path from outside the crate.
            prefix.push("::".into());
            *i += 1;
        } else if let Some(ident) = token.ident() {
            prefix.push(ident.to_string());
            *i += 1;
            if t.get(*i).is_some_and(|t| t.is("::")) {
                *i += 1;
                continue;
            }
            if ident == "self" && prefix.len() > 1 {
                prefix.pop();
            }
            let mut name = prefix.last().cloned();
            if t.get(*i).is_some_and(|t| t.is("as")) {
                name = t.get(*i + 1).and_then(Token::ident).map(str::to_string);
                *i += 2;
            }
            out.push(Use {
                segments: prefix,
                name,
            });
            return;
        } else {
            return;
        }
    }
}

impl Crate {
    /// The files its modules are read from.
    pub fn files(&self) -> BTreeSet<&Path> {
        self.modules.iter().map(|m| m.file.as_path()).collect()
    }

    fn add_child(&mut self, parent: usize, name: &str, file: PathBuf) -> usize {
        let id = self.modules.len();
        self.modules.push(Module {
            name: format!("{}::{name}", self.modules[parent].name),
            parent: Some(parent),
            file,
            ..Module::default()
        });
        self.modules[parent].children.insert(name.to_string(), id);
        self.modules[parent].items.insert(name.to_string());
        id
    }

    /// Reads the body `t` of module `id`, whose file modules are found in `dir`.
    fn parse(
        &mut self,
        id: usize,
        t: &[Token],
        dir: &Path,
        read: &dyn Fn(&Path) -> Option<String>,
    ) {
        let file = self.modules[id].file.clone();
        let (mut i, mut depth) = (0usize, 0usize);
        let mut path_attribute: Option<String> = None;
        while i < t.len() {
            let token = &t[i];
            // Attributes: only `#[path = ".."]` matters, for the `mod` that follows.
            if let Some((end, path)) = attribute(t, i) {
                path_attribute = path.or(path_attribute);
                i = end;
                continue;
            }
            if token.is("mod") {
                if let Some(name) = t.get(i + 1).and_then(Token::ident) {
                    if t.get(i + 2).is_some_and(|t| t.is("{")) {
                        let close = closing(t, i + 2);
                        let child = self.add_child(id, name, file.clone());
                        self.parse(child, &t[i + 3..close], &dir.join(name), read);
                        i = close + 1;
                    } else {
                        let (child_file, child_dir) =
                            module_file(&file, dir, name, path_attribute.take(), read);
                        let child = self.add_child(id, name, child_file.clone());
                        match read(&child_file) {
                            Some(text) => self.parse(child, &tokens(&text), &child_dir, read),
                            None => self.missing.push(child_file.display().to_string()),
                        }
                        i += 3;
                    }
                    continue;
                }
            }
            if !token.is("pub") && !token.is("(") && !token.is("crate") && !token.is(")") {
                path_attribute = None;
            }
            if token.is("{") {
                depth += 1;
            } else if token.is("}") {
                depth = depth.saturating_sub(1);
            } else if token.is("use") {
                let mut leaves = Vec::new();
                i += 1;
                use_tree(t, &mut i, Vec::new(), &mut leaves);
                let module = &mut self.modules[id];
                for leaf in leaves {
                    module.references.push(Reference {
                        segments: leaf.segments.clone(),
                        line: token.line,
                    });
                    if depth == 0 {
                        module.imports.push(leaf);
                    }
                }
                continue;
            } else if depth == 0 && ITEM_KEYWORDS.iter().any(|k| token.is(k)) {
                if let Some(name) = t.get(i + 1).and_then(Token::ident) {
                    self.modules[id].items.insert(name.to_string());
                }
            } else if token.is("macro_rules") && t.get(i + 1).is_some_and(|t| t.is("!")) {
                if let Some(name) = t.get(i + 2).and_then(Token::ident) {
                    self.modules[id].items.insert(name.to_string());
                }
            } else if token.ident().is_some()
                && t.get(i + 1).is_some_and(|t| t.is("::"))
                && !(i > 0 && t[i - 1].is("::"))
            {
                let (segments, end) = path_at(t, i);
                self.modules[id].references.push(Reference {
                    segments,
                    line: token.line,
                });
                i = end;
                continue;
            }
            i += 1;
        }
    }

    /// Where a path written in module `from` starts within the crate and what of it is left:
    /// `None` for a path that leaves the crate (another crate, `std`, a local name).
    fn base<'a>(&self, from: usize, segments: &'a [String]) -> Option<(usize, &'a [String])> {
        let first = segments.first()?;
        match first.as_str() {
            "crate" | "$crate" => Some((0, &segments[1..])),
            "self" => Some((from, &segments[1..])),
            "super" => {
                let ups = segments.iter().take_while(|s| *s == "super").count();
                let mut m = from;
                for _ in 0..ups {
                    m = self.modules[m].parent?;
                }
                Some((m, &segments[ups..]))
            }
            name if self.modules[from].children.contains_key(name) => Some((from, segments)),
            _ => None,
        }
    }

    /// The module that holds what `rest` names from module `m`: `Some((module, found))`, found
    /// when the name is a module, an item or an import of it (not found, it is taken as `m`'s
    /// own: made by a macro, an enum's variant); `None` when an import takes it out of the
    /// crate (`pub use other_crate::Item`).
    fn walk(&self, m: usize, rest: &[String], hops: usize) -> Option<(usize, bool)> {
        let Some(name) = rest.first() else {
            return Some((m, true));
        };
        let module = &self.modules[m];
        if let Some(&child) = module.children.get(name) {
            return self.walk(child, &rest[1..], hops);
        }
        if name == "super" {
            if let Some(parent) = module.parent {
                return self.walk(parent, &rest[1..], hops);
            }
        }
        if module.items.contains(name) || hops > 16 {
            return Some((m, true));
        }
        if let Some(import) = module
            .imports
            .iter()
            .find(|u| u.name.as_ref() == Some(name))
        {
            let (base, path) = self.base(m, &import.segments)?;
            let through: Vec<String> = path.iter().chain(&rest[1..]).cloned().collect();
            return self.walk(base, &through, hops + 1);
        }
        for glob in module.imports.iter().filter(|u| u.name.is_none()) {
            let Some((base, path)) = self.base(m, &glob.segments) else {
                continue;
            };
            let Some((source, true)) = self.walk(base, path, hops + 1) else {
                continue;
            };
            if source == m {
                continue;
            }
            if let Some((holder, true)) = self.walk(source, rest, hops + 1) {
                return Some((holder, true));
            }
        }
        Some((m, false))
    }

    /// Which module depends on which.
    pub fn dependencies(&self) -> Graph {
        let mut graph = Graph::new();
        for (from, module) in self.modules.iter().enumerate() {
            let edges = graph.entry(module.name.clone()).or_default();
            for r in &module.references {
                let Some((base, rest)) = self.base(from, &r.segments) else {
                    continue;
                };
                let Some((to, _)) = self.walk(base, rest, 0) else {
                    continue;
                };
                if to != from {
                    edges
                        .entry(self.modules[to].name.clone())
                        .or_insert_with(|| Evidence {
                            file: module.file.clone(),
                            line: r.line,
                            path: r.segments.join("::"),
                        });
                }
            }
        }
        graph
    }
}

/// The circles of `graph`: per strongly connected component of more than one module, its
/// modules (sorted) and one shortest circle through the first of them, as the list of modules
/// it passes, first and last the same.
pub fn cycles(graph: &Graph) -> Vec<(Vec<String>, Vec<String>)> {
    let mut out = Vec::new();
    for component in components(graph) {
        if component.len() < 2 {
            continue;
        }
        let start = &component[0];
        let inside: BTreeSet<&String> = component.iter().collect();
        // Breadth first from `start` back to it, inside the component.
        let mut before: BTreeMap<&String, &String> = BTreeMap::new();
        let mut queue = VecDeque::from([start]);
        let mut last = None;
        while let Some(m) = queue.pop_front() {
            for next in graph[m].keys().filter(|n| inside.contains(n)) {
                if next == start {
                    last = Some(m);
                    queue.clear();
                    break;
                }
                if !before.contains_key(next) {
                    before.insert(next, m);
                    queue.push_back(next);
                }
            }
        }
        let mut circle = vec![start.clone()];
        let mut at = last.expect("a component of several modules has a circle");
        while at != start {
            circle.push(at.clone());
            at = before[at];
        }
        circle.push(start.clone());
        circle.reverse();
        out.push((component, circle));
    }
    out
}

/// The strongly connected components of `graph` (Tarjan's algorithm), each sorted.
fn components(graph: &Graph) -> Vec<Vec<String>> {
    struct State<'a> {
        graph: &'a Graph,
        index: BTreeMap<&'a String, usize>,
        low: BTreeMap<&'a String, usize>,
        stack: Vec<&'a String>,
        on_stack: BTreeSet<&'a String>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a String) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.graph[v].keys() {
            let Some(w) = s.graph.get_key_value(w).map(|(k, _)| k) else {
                continue;
            };
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.low[v].min(s.low[w]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(w) {
                let low = s.low[v].min(s.index[w]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.clone());
                if w == v {
                    break;
                }
            }
            component.sort();
            s.out.push(component);
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

/// The crate of `files` (path and text, the first its root) has the `dependencies` (each as
/// "a -> b", all of them) and the `circles` (each as "a -> b -> a").
fn check(files: &[(&str, &str)], dependencies: &[&str], circles: &[&str]) {
    let text: BTreeMap<PathBuf, String> = files
        .iter()
        .map(|(p, t)| (PathBuf::from(p), t.to_string()))
        .collect();
    let krate = read_crate(Path::new(files[0].0), &|p| text.get(p).cloned());
    let what = files[0].1;
    assert!(
        krate.missing.is_empty(),
        "{what}: missing {:?}",
        krate.missing
    );
    assert_eq!(
        krate.files().len(),
        files.len(),
        "{what}: {:?}",
        krate.files()
    );
    let graph = krate.dependencies();
    let found: Vec<String> = graph
        .iter()
        .flat_map(|(from, to)| to.keys().map(move |to| format!("{from} -> {to}")))
        .collect();
    assert_eq!(found, dependencies, "{what}");
    let found: Vec<String> = cycles(&graph)
        .into_iter()
        .map(|(_, circle)| circle.join(" -> "))
        .collect();
    assert_eq!(found, circles, "{what}");
}

#[test]
fn module_dependencies_are_read_from_the_source() {
    // A parent and its child naming each other's items is a circle; declaring the child is no
    // dependency, and neither is a path of another crate.
    check(
        &[
            (
                "src/lib.rs",
                "mod a;\nmod b;\nuse std::fmt;\nfn f() { ipc_types::x(); }",
            ),
            ("src/a.rs", "use crate::b::X;"),
            ("src/b.rs", "pub struct X;\nfn g() { crate::a::f(); }"),
        ],
        &["crate::a -> crate::b", "crate::b -> crate::a"],
        &["crate::a -> crate::b -> crate::a"],
    );
    check(
        &[
            (
                "src/lib.rs",
                "pub mod a;\npub use a::Thing;\npub struct Error;",
            ),
            ("src/a.rs", "use super::Error;\npub struct Thing;"),
        ],
        &["crate -> crate::a", "crate::a -> crate"],
        &["crate -> crate::a -> crate"],
    );
    // A name the root re-exports belongs to the module that declares it, through a `use` or a
    // glob.
    check(
        &[
            ("src/lib.rs", "mod error;\nmod a;\npub use error::Error;"),
            ("src/error.rs", "pub enum Error {}"),
            ("src/a.rs", "fn f() -> crate::Error { todo!() }"),
        ],
        &["crate -> crate::error", "crate::a -> crate::error"],
        &[],
    );
    // What the root re-exports of another crate is that crate's.
    check(
        &[
            ("src/lib.rs", "mod a;\npub use other::Thing;"),
            ("src/a.rs", "use crate::Thing;"),
        ],
        &[],
        &[],
    );
    check(
        &[
            ("src/lib.rs", "mod error;\nmod a;\npub use self::error::*;"),
            ("src/error.rs", "pub enum Error {}"),
            ("src/a.rs", "use crate::{Error as E, error};"),
        ],
        &["crate -> crate::error", "crate::a -> crate::error"],
        &[],
    );
    // `use super::*` names the parent; a nested module's `super::super` the grandparent; a
    // group names each module in it.
    check(
        &[
            ("src/main.rs", "mod a;\nmod b;\nfn main() { a::run(); }"),
            ("src/a.rs", "mod inner;\nuse super::*;\npub fn run() {}"),
            (
                "src/a/inner.rs",
                "use crate::{a::{self, run}, b::{B, c::C}};\nfn f() { super::super::main() }",
            ),
            ("src/b/mod.rs", "pub mod c;\npub struct B;"),
            ("src/b/c.rs", "pub struct C;"),
        ],
        &[
            "crate -> crate::a",
            "crate::a -> crate",
            "crate::a::inner -> crate",
            "crate::a::inner -> crate::a",
            "crate::a::inner -> crate::b",
            "crate::a::inner -> crate::b::c",
        ],
        &["crate -> crate::a -> crate"],
    );
    // Inline modules, `#[path]`, and macros' `$crate`.
    check(
        &[
            (
                "src/bin/tool.rs",
                "#[cfg(test)]\n#[path = \"../shared/x.rs\"]\nmod x;\n\
                 mod inner { pub fn f() { super::g() } }\nfn g() {}\n\
                 macro_rules! m { () => { $crate::x::y() } }",
            ),
            ("src/shared/x.rs", "pub fn y() { crate::inner::f() }"),
        ],
        &[
            "crate -> crate::x",
            "crate::inner -> crate",
            "crate::x -> crate::inner",
        ],
        &["crate -> crate::x -> crate::inner -> crate"],
    );
    // Comments, strings and character literals name nothing; a `'{'` opens no block, so the
    // root's `f` is its own and not the glob's.
    check(
        &[
            (
                "src/lib.rs",
                "mod a;\nmod b;\npub use b::*;\n// crate::a::x\n/* crate::a::y /* nested */ */\n\
                 const OPEN: char = '{';\nconst S: &str = \"crate::a::z\";\n\
                 const R: &str = r#\"crate::a::\"q\"#;\npub fn f<'a>(x: &'a str) {}",
            ),
            ("src/a.rs", "use crate::f;"),
            ("src/b.rs", "pub fn f() {}"),
        ],
        &["crate -> crate::b", "crate::a -> crate"],
        &[],
    );
}
