//! The library's public interface, listed in `crates/armdyn/public-api.txt` and checked here, so
//! that every change of it shows in a diff (and in review) and none happens by accident.
//!
//! The listing is read from the source with `syn`: starting at `src/lib.rs`, every module that is
//! `pub` all the way down, and in it every `pub` item with its signature (bodies dropped, doc
//! comments dropped, `#[deprecated]` kept), every `pub use` re-export as written, the `pub`
//! fields of structs, the variants of enums, the `pub` methods of inherent impls and the trait
//! impls of the crate's own types. Items under `#[cfg(test)]`, `#[cfg(doctest)]` or
//! `#[doc(hidden)]` are left out. Items that a macro generates (the batch kernels of
//! `batch::kernel`'s `kernels!` table) appear as the macro call, not expanded.
//!
//! After an intended change: `UPDATE_PUBLIC_API=1 cargo test -p armdyn --test public_api`, then
//! read the diff of `public-api.txt` and say in CHANGELOG.md what changed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use syn::{Attribute, ImplItem, Item, TraitItem, Visibility};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn is_public(v: &Visibility) -> bool {
    matches!(v, Visibility::Public(_))
}

/// Whether the attributes leave the item out of the public interface.
fn hidden(attrs: &[Attribute]) -> bool {
    attrs.iter().any(|a| {
        let Ok(list) = a.meta.require_list() else { return false };
        let inner = list.tokens.to_string();
        (a.path().is_ident("cfg") && (inner == "test" || inner == "doctest"))
            || (a.path().is_ident("doc") && inner == "hidden")
    })
}

/// The attributes worth listing (`#[deprecated]`, `#[non_exhaustive]`), the rest dropped.
fn kept_attributes(attrs: &[Attribute]) -> Vec<Attribute> {
    attrs
        .iter()
        .filter(|a| a.path().is_ident("deprecated") || a.path().is_ident("non_exhaustive"))
        .cloned()
        .collect()
}

/// One item printed by prettyplease, its body removed, on as few lines as prettyplease allows.
fn print(item: Item) -> String {
    let file = syn::File { shebang: None, attrs: vec![], items: vec![item] };
    let text = prettyplease::unparse(&file);
    text.trim_end().to_string()
}

/// A signature on one line: prettyplease's lines joined, its trailing commas and empty body gone.
fn one_line(text: &str) -> String {
    let joined = text.lines().map(str::trim).collect::<Vec<_>>().join(" ");
    let joined = joined.replace("( ", "(").replace(", )", ")").replace(" )", ")").replace("< ", "<");
    joined.trim_end_matches(" {}").to_string()
}

fn strip_fn(mut f: syn::ItemFn) -> Item {
    f.attrs = kept_attributes(&f.attrs);
    f.block = Box::new(syn::parse_quote!({}));
    Item::Fn(f)
}

/// A const, static, type alias or `use` item (`$x`, of `Item::$variant`) listed on one line with
/// its kept attributes only.
macro_rules! one_line_item {
    ($lister:ident, $path:ident, $variant:ident, $x:ident) => {{
        let mut $x = $x.clone();
        $x.attrs = kept_attributes(&$x.attrs);
        $lister.line($path, &one_line(&print(Item::$variant($x))));
    }};
}

struct Lister {
    out: String,
}

impl Lister {
    fn line(&mut self, path: &str, text: &str) {
        // Multi-line items (structs, enums, traits): each line under the module path.
        let mut lines = text.lines();
        if let Some(first) = lines.next() {
            writeln!(self.out, "{path}: {first}").unwrap();
        }
        for l in lines {
            writeln!(self.out, "{path}: {l}").unwrap();
        }
    }

    fn module(&mut self, path: &str, file: &Path, items: &[Item]) {
        for item in items {
            self.item(path, file, item);
        }
    }

    fn item(&mut self, path: &str, file: &Path, item: &Item) {
        match item {
            Item::Mod(m) if is_public(&m.vis) && !hidden(&m.attrs) => {
                let child = format!("{path}::{}", m.ident);
                let attrs = kept_attributes(&m.attrs);
                let deprecated = if attrs.is_empty() { "" } else { " (deprecated)" };
                self.line(path, &format!("pub mod {}{deprecated}", m.ident));
                match &m.content {
                    Some((_, inner)) => self.module(&child, file, inner),
                    None => {
                        let (items, child_file) = read_module(file, &m.ident.to_string(), &m.attrs);
                        self.module(&child, &child_file, &items);
                    }
                }
            }
            Item::Fn(f) if is_public(&f.vis) && !hidden(&f.attrs) => {
                self.line(path, &one_line(&print(strip_fn(f.clone()))));
            }
            Item::Struct(s) if is_public(&s.vis) && !hidden(&s.attrs) => {
                let mut s = s.clone();
                s.attrs = kept_attributes(&s.attrs);
                if let syn::Fields::Named(named) = &mut s.fields {
                    named.named = named
                        .named
                        .iter()
                        .filter(|f| is_public(&f.vis) && !hidden(&f.attrs))
                        .cloned()
                        .map(|mut f| {
                            f.attrs.clear();
                            f
                        })
                        .collect();
                }
                if let syn::Fields::Unnamed(unnamed) = &mut s.fields {
                    for f in unnamed.unnamed.iter_mut() {
                        f.attrs.clear();
                        if !is_public(&f.vis) {
                            f.ty = syn::parse_quote!(_);
                        }
                    }
                }
                self.line(path, &print(Item::Struct(s)));
            }
            Item::Enum(e) if is_public(&e.vis) && !hidden(&e.attrs) => {
                let mut e = e.clone();
                e.attrs = kept_attributes(&e.attrs);
                for v in e.variants.iter_mut() {
                    v.attrs = kept_attributes(&v.attrs);
                    for f in v.fields.iter_mut() {
                        f.attrs.clear();
                    }
                }
                self.line(path, &print(Item::Enum(e)));
            }
            Item::Trait(t) if is_public(&t.vis) && !hidden(&t.attrs) => {
                let mut t = t.clone();
                t.attrs = kept_attributes(&t.attrs);
                for ti in t.items.iter_mut() {
                    match ti {
                        TraitItem::Fn(f) => {
                            f.attrs = kept_attributes(&f.attrs);
                            f.default = None;
                            f.semi_token = Some(Default::default());
                        }
                        TraitItem::Const(c) => {
                            c.attrs.clear();
                            c.default = None;
                        }
                        TraitItem::Type(ty) => ty.attrs.clear(),
                        _ => {}
                    }
                }
                self.line(path, &print(Item::Trait(t)));
            }
            Item::Const(c) if is_public(&c.vis) && !hidden(&c.attrs) => one_line_item!(self, path, Const, c),
            Item::Static(s) if is_public(&s.vis) && !hidden(&s.attrs) => {
                one_line_item!(self, path, Static, s)
            }
            Item::Type(t) if is_public(&t.vis) && !hidden(&t.attrs) => one_line_item!(self, path, Type, t),
            Item::Use(u) if is_public(&u.vis) && !hidden(&u.attrs) => one_line_item!(self, path, Use, u),
            Item::Macro(m) if !hidden(&m.attrs) => {
                let exported = m.attrs.iter().any(|a| a.path().is_ident("macro_export"));
                if exported {
                    let name = m.ident.as_ref().map(|i| i.to_string()).unwrap_or_default();
                    self.line(path, &format!("macro_rules! {name}"));
                } else if m.ident.is_none() {
                    // A macro call at item level generates public items (the kernel table).
                    let name = m.mac.path.segments.last().map(|s| s.ident.to_string()).unwrap_or_default();
                    self.line(path, &format!("{name}! {{ .. }} (generated items)"));
                }
            }
            Item::Impl(i) if !hidden(&i.attrs) => self.implementation(path, i),
            _ => {}
        }
    }

    fn implementation(&mut self, path: &str, i: &syn::ItemImpl) {
        let mut header = i.clone();
        header.attrs.clear();
        header.items.clear();
        let head = print(Item::Impl(header));
        let head = head.trim_end_matches('}').trim_end().trim_end_matches('{').trim_end().to_string();
        if i.trait_.is_some() {
            // Trait impls are part of the interface (Clone, Debug, From, Display, …).
            self.line(path, &one_line(&head));
            return;
        }
        for item in &i.items {
            match item {
                ImplItem::Fn(f) if is_public(&f.vis) && !hidden(&f.attrs) => {
                    let g = syn::ItemFn {
                        attrs: kept_attributes(&f.attrs),
                        vis: f.vis.clone(),
                        sig: f.sig.clone(),
                        block: Box::new(syn::parse_quote!({})),
                    };
                    self.line(path, &format!("{} :: {}", one_line(&head), one_line(&print(Item::Fn(g)))));
                }
                ImplItem::Const(c) if is_public(&c.vis) && !hidden(&c.attrs) => {
                    let mut c = c.clone();
                    c.attrs.clear();
                    let text = print(Item::Const(syn::ItemConst {
                        attrs: vec![],
                        vis: c.vis,
                        const_token: c.const_token,
                        ident: c.ident,
                        generics: c.generics,
                        colon_token: c.colon_token,
                        ty: Box::new(c.ty),
                        eq_token: c.eq_token,
                        expr: Box::new(c.expr),
                        semi_token: c.semi_token,
                    }));
                    self.line(path, &format!("{} :: {}", one_line(&head), one_line(&text)));
                }
                _ => {}
            }
        }
    }
}

/// The items of module `name` declared in `parent` (`name.rs` or `name/mod.rs` beside it, or
/// `#[path]`).
fn read_module(parent: &Path, name: &str, attrs: &[Attribute]) -> (Vec<Item>, PathBuf) {
    let stem = parent.file_stem().unwrap().to_string_lossy();
    let dir = if stem == "lib" || stem == "mod" {
        parent.parent().unwrap().to_path_buf()
    } else {
        parent.parent().unwrap().join(stem.as_ref())
    };
    let explicit = attrs.iter().find(|a| a.path().is_ident("path")).map(|a| {
        let syn::Meta::NameValue(nv) = &a.meta else { panic!("#[path] without a value") };
        let syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(s), .. }) = &nv.value else {
            panic!("#[path] not a string")
        };
        dir.join(s.value())
    });
    let candidates = [dir.join(format!("{name}.rs")), dir.join(name).join("mod.rs")];
    let file = explicit
        .or_else(|| candidates.iter().find(|p| p.exists()).cloned())
        .unwrap_or_else(|| panic!("module {name} of {} not found", parent.display()));
    let text = std::fs::read_to_string(&file).unwrap();
    let parsed = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    (parsed.items, file)
}

fn listing() -> String {
    let lib = crate_dir().join("src/lib.rs");
    let parsed = syn::parse_file(&std::fs::read_to_string(&lib).unwrap()).unwrap();
    let mut lister = Lister {
        out: String::from(
            "# The public interface of the armdyn library, generated by tests/public_api.rs.\n\
             # After an intended change: UPDATE_PUBLIC_API=1 cargo test -p armdyn --test public_api\n",
        ),
    };
    lister.module("armdyn", &lib, &parsed.items);
    lister.out
}

#[test]
fn the_public_interface_is_the_one_listed_in_public_api_txt() {
    let path = crate_dir().join("public-api.txt");
    let now = listing();
    if std::env::var_os("UPDATE_PUBLIC_API").is_some() {
        std::fs::write(&path, &now).unwrap();
        return;
    }
    let listed = std::fs::read_to_string(&path).unwrap_or_default();
    if listed != now {
        let old: std::collections::BTreeSet<&str> = listed.lines().collect();
        let new: std::collections::BTreeSet<&str> = now.lines().collect();
        let mut diff = String::new();
        for l in old.difference(&new).take(40) {
            writeln!(diff, "- {l}").unwrap();
        }
        for l in new.difference(&old).take(40) {
            writeln!(diff, "+ {l}").unwrap();
        }
        panic!(
            "the public interface differs from crates/armdyn/public-api.txt:\n{diff}\n\
             if the change is intended: UPDATE_PUBLIC_API=1 cargo test -p armdyn --test public_api, \
             and say what changed in CHANGELOG.md"
        );
    }
}

#[test]
fn the_listing_sees_the_main_entry_points() {
    let now = listing();
    for needle in [
        "armdyn: pub use algorithms::rnea::{bias, friction_torque, rnea, rnea_with_forces};",
        "armdyn::algorithms::rnea: pub fn rnea<",
        "armdyn::data: impl<S: Real> Data<S> :: pub fn with_scalar(model: &Model) -> Self",
        "armdyn::model: pub struct Model",
    ] {
        assert!(now.contains(needle), "the listing lacks `{needle}`");
    }
    assert!(!now.contains("pub(crate)"), "crate-private items leaked into the listing");
}
