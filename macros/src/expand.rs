//! The expansion of `robot!`, on `proc_macro2` tokens: the arguments → the spec (a file or
//! inline text) → `pdac_codegen::compile` → `pdac_codegen::build::emit_compiled` → the emitted
//! items, re-parsed, after the `include_bytes!` lines that track the files read. Every failure
//! becomes one `compile_error!` at the token it is about.

use std::path::{Path, PathBuf};

use pdac_codegen::InertiaPolicy;
use pdac_codegen::build::BuildError;
use pdac_codegen::compile::compile;
use pdac_codegen::diagnostics::Diagnostics;
use pdac_codegen::spec::parse_spec;
use proc_macro2::{Span, TokenStream};
use quote::quote;
use syn::parse::{Parse, ParseStream, Parser};
use syn::punctuated::Punctuated;
use syn::{Ident, LitStr, Token};

/// The keys `robot!` takes.
const KEYS: [&str; 3] = ["path", "spec", "inertia"];

/// What the macro knows of its caller.
#[derive(Debug, Clone, Default)]
pub(crate) struct Context {
    /// `CARGO_MANIFEST_DIR` of the calling crate.
    pub manifest_dir: Option<PathBuf>,
    /// The source file that calls the macro, as rustc names it (relative to rustc's working
    /// folder, or absolute).
    pub call_file: Option<PathBuf>,
}

impl Context {
    /// The folders a relative path is looked up in, in order.
    fn bases(&self) -> Vec<PathBuf> {
        let mut bases: Vec<PathBuf> = self.manifest_dir.iter().cloned().collect();
        if let Some(dir) = self.call_file.as_deref().and_then(Path::parent) {
            bases.push(dir.to_path_buf());
        }
        bases
    }

    /// The first existing file of `rel` in [`Context::bases`]; else every place looked in.
    fn find(&self, rel: &str) -> Result<PathBuf, Vec<PathBuf>> {
        let rel = Path::new(rel);
        if rel.is_absolute() {
            return if rel.is_file() {
                Ok(rel.to_path_buf())
            } else {
                Err(vec![rel.to_path_buf()])
            };
        }
        let tried: Vec<PathBuf> = self.bases().iter().map(|b| b.join(rel)).collect();
        match tried.iter().find(|p| p.is_file()) {
            Some(p) => Ok(p.clone()),
            None => Err(tried),
        }
    }

    /// Why `rel` was not found at the places `tried` ([`Context::find`]).
    fn not_found(&self, rel: &str, tried: &[PathBuf]) -> String {
        let shown: Vec<String> = tried
            .iter()
            .map(|p| match &self.manifest_dir {
                Some(m) => match p.strip_prefix(m) {
                    Ok(r) => format!("`$CARGO_MANIFEST_DIR/{}`", r.display()),
                    Err(_) => format!("`{}`", p.display()),
                },
                None => format!("`{}`", p.display()),
            })
            .collect();
        let why = match shown.as_slice() {
            [one] => format!("{one} does not exist"),
            many => format!("neither {} exists", many.join(" nor ")),
        };
        format!("cannot find the robot spec `{rel}`: {why}")
    }

    /// `text` with the bases' prefixes removed from the paths in it, so that messages show
    /// paths relative to the manifest folder (or the calling file's folder), not absolute ones.
    fn relative(&self, text: &str) -> String {
        let mut prefixes: Vec<String> = self
            .bases()
            .iter()
            .map(|b| format!("{}/", b.display()))
            .filter(|p| p != "/")
            .collect();
        prefixes.sort_by_key(|p| std::cmp::Reverse(p.len()));
        let mut out = text.to_string();
        for p in &prefixes {
            out = out.replace(p.as_str(), "");
        }
        out
    }
}

/// One `key = "value"` argument.
struct Arg {
    key: Ident,
    value: LitStr,
}

impl Parse for Arg {
    fn parse(input: ParseStream) -> syn::Result<Arg> {
        let key: Ident = input.parse()?;
        input.parse::<Token![=]>()?;
        let value: LitStr = input.parse()?;
        Ok(Arg { key, value })
    }
}

/// Where the spec comes from.
enum Source {
    /// `path = "…"`: a spec file.
    Path(LitStr),
    /// `spec = "…"`: the spec's text.
    Inline(LitStr),
}

impl Source {
    fn literal(&self) -> &LitStr {
        match self {
            Source::Path(l) | Source::Inline(l) => l,
        }
    }
}

/// The expansion of `robot!(input)`: the emitted items, or a `compile_error!`.
pub(crate) fn robot(input: TokenStream, cx: &Context) -> TokenStream {
    match try_robot(input, cx) {
        Ok(tokens) => tokens,
        Err(e) => e.to_compile_error(),
    }
}

fn try_robot(input: TokenStream, cx: &Context) -> syn::Result<TokenStream> {
    let (source, inertia) = arguments(input)?;
    if cx.manifest_dir.is_none() && cx.call_file.is_none() {
        return Err(syn::Error::new_spanned(
            source.literal(),
            "robot!: CARGO_MANIFEST_DIR is not set and the calling file is unknown: \
             build with cargo",
        ));
    }
    let lit = source.literal();
    let (spec, spec_file, name) = match &source {
        Source::Path(lit) => {
            let rel = lit.value();
            let file = cx
                .find(&rel)
                .map_err(|tried| syn::Error::new_spanned(lit, cx.not_found(&rel, &tried)))?;
            let text = pdac_codegen::input::read_input(&file).map_err(|e| {
                syn::Error::new_spanned(lit, format!("cannot read the robot spec `{rel}`: {e}"))
            })?;
            let spec =
                parse_spec(&text, Some(&file)).map_err(|e| spec_error(lit, &rel, &e.into(), cx))?;
            (spec, Some(file), rel)
        }
        Source::Inline(lit) => {
            let text = lit.value();
            let mut spec =
                parse_spec(&text, None).map_err(|e| spec_error(lit, "<spec>", &e.into(), cx))?;
            // The URDF of an inline spec is found like a `path`; if it is nowhere, the compiler
            // reports it at the first place looked in.
            let urdf = spec.urdf.to_string_lossy().into_owned();
            spec.urdf = match cx.find(&urdf) {
                Ok(p) => p,
                Err(tried) => tried.into_iter().next().unwrap_or(spec.urdf),
            };
            (spec, None, "<spec>".to_string())
        }
    };
    let mut spec = spec;
    if let Some(policy) = inertia {
        spec.inertia = policy;
    }
    let urdf_file = spec.urdf.clone();
    let compiled = compile(spec, &[]).map_err(|e| spec_error(lit, &name, &e, cx))?;
    let text = match pdac_codegen::build::emit_compiled(compiled, "pdac_macros::robot!") {
        Ok(text) => text,
        // A contact on an unknown link, found when its point is built.
        Err(BuildError::Compile(e)) => return Err(spec_error(lit, &name, &e, cx)),
        Err(e) => {
            return Err(syn::Error::new_spanned(
                lit,
                format!(
                    "cannot emit the robot's code: {}",
                    cx.relative(&e.to_string())
                ),
            ));
        }
    };
    // The emitted header is inner doc comments, which are not allowed among items: drop it.
    let file: syn::File = syn::parse_str(&text).map_err(|e| {
        syn::Error::new_spanned(
            lit,
            format!("the emitted code does not parse (a bug of pdac): {e}"),
        )
    })?;
    let items = file.items;
    let tracked = spec_file
        .iter()
        .chain(std::iter::once(&urdf_file))
        .map(|p| {
            let p = std::path::absolute(p).unwrap_or_else(|_| p.clone());
            LitStr::new(&p.to_string_lossy(), Span::call_site())
        });
    Ok(quote! {
        #(const _: &[u8] = ::core::include_bytes!(#tracked);)*
        #(#items)*
    })
}

/// The spec's source and the inertia policy (`inertia = "strict" | "as-given" | "balance"`,
/// over the spec's `[robot].inertia`) from the arguments, or every problem of them.
fn arguments(input: TokenStream) -> syn::Result<(Source, Option<InertiaPolicy>)> {
    let args = Punctuated::<Arg, Token![,]>::parse_terminated.parse2(input)?;
    let mut errors: Option<syn::Error> = None;
    let mut push = |e: syn::Error| match &mut errors {
        Some(all) => all.combine(e),
        None => errors = Some(e),
    };
    let mut source: Option<(Ident, Source)> = None;
    let mut inertia: Option<(Ident, InertiaPolicy)> = None;
    for Arg { key, value } in args {
        let name = key.to_string();
        if name == "inertia" {
            match (&inertia, value.value().parse::<InertiaPolicy>()) {
                (Some(_), _) => push(syn::Error::new_spanned(&key, "`inertia` is given twice")),
                (None, Ok(p)) => inertia = Some((key, p)),
                (None, Err(e)) => push(syn::Error::new_spanned(&value, e)),
            }
            continue;
        }
        let this = match name.as_str() {
            "path" => Source::Path(value),
            "spec" => Source::Inline(value),
            _ => {
                let hint = match closest(&name) {
                    Some(k) => format!(" (did you mean `{k}`?)"),
                    None => String::new(),
                };
                push(syn::Error::new_spanned(
                    &key,
                    format!(
                        "unknown argument `{name}`{hint}: robot! takes `path = \"<spec file>\"` \
                         or `spec = \"<spec text>\"`, and optionally `inertia = \"…\"`"
                    ),
                ));
                continue;
            }
        };
        match &source {
            Some((first, _)) if *first == name => push(syn::Error::new_spanned(
                &key,
                format!("`{name}` is given twice"),
            )),
            Some((first, _)) => push(syn::Error::new_spanned(
                &key,
                format!("`{name}` and `{first}` exclude each other: give one of them"),
            )),
            None => source = Some((key, this)),
        }
    }
    if let Some(e) = errors {
        return Err(e);
    }
    let source = source.map(|(_, s)| s).ok_or_else(|| {
        syn::Error::new(
            Span::call_site(),
            "robot! needs `path = \"<spec file>\"` or `spec = \"<spec text>\"`",
        )
    })?;
    Ok((source, inertia.map(|(_, p)| p)))
}

/// The known key within two edits of `name`, if any.
fn closest(name: &str) -> Option<&'static str> {
    KEYS.iter()
        .map(|k| (edit_distance(name, k), *k))
        .filter(|(d, _)| *d <= 2)
        .min()
        .map(|(_, k)| k)
}

/// Levenshtein distance, in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The errors of a spec as one error at `lit`: a line each, `name:line:col: message` (as
/// [`Diagnostics`] renders them, the spec named `name`), paths relative to the caller.
fn spec_error(lit: &LitStr, name: &str, errors: &Diagnostics, cx: &Context) -> syn::Error {
    let spec = errors.spec.name();
    let lines: Vec<String> = errors
        .iter()
        .map(|d| {
            let line = errors.render(d);
            let rest = line.strip_prefix(spec.as_str()).unwrap_or(&line);
            format!("{name}{}", cx.relative(rest))
        })
        .collect();
    syn::Error::new_spanned(lit, lines.join("\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The workspace root, which holds `robots/`.
    fn workspace() -> Context {
        Context {
            manifest_dir: Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("..")),
            call_file: None,
        }
    }

    fn expand(input: TokenStream) -> String {
        robot(input, &workspace()).to_string()
    }

    /// The messages of the `compile_error!`s of an expansion.
    fn errors(expansion: &str) -> Vec<String> {
        let file: syn::File = syn::parse_str(expansion).expect("an expansion parses");
        file.items
            .iter()
            .filter_map(|item| match item {
                syn::Item::Macro(m)
                    if m.mac.path.segments.last().map(|s| s.ident.to_string())
                        == Some("compile_error".to_string()) =>
                {
                    Some(m.mac.parse_body::<LitStr>().expect("a message").value())
                }
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_spec_file_expands_to_the_emitted_items() {
        let out = expand(quote!(path = "robots/gorilla2/sagittal.toml"));
        assert!(errors(&out).is_empty(), "{out}");
        for want in [
            "pub struct Params",
            "pub struct Robot",
            "pub struct PhaseMain",
            ":: pdac_runtime :: FullModel < 3usize > for Robot",
            ":: pdac_runtime :: ReducedModel < 3usize > for PhaseMain",
        ] {
            assert!(out.contains(want), "no `{want}` in the expansion");
        }
        // Both files are tracked, by absolute paths.
        let tracked: Vec<&str> = out
            .split(":: core :: include_bytes ! (\"")
            .skip(1)
            .map(|s| s.split('"').next().unwrap_or(""))
            .collect();
        assert_eq!(tracked.len(), 2, "{tracked:?}");
        assert!(tracked[0].ends_with("robots/gorilla2/sagittal.toml"));
        assert!(tracked[1].ends_with("robots/gorilla2/sagittal.urdf"));
        assert!(tracked.iter().all(|p| Path::new(p).is_absolute()));
        // No inner attribute (the emitted header) is left.
        assert!(!out.contains("# !"));
    }

    #[test]
    fn an_inline_spec_expands_with_its_urdf_found_in_the_manifest_folder() {
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/sagittal.toml"),
        )
        .expect("the reference spec")
        .replace("\"sagittal.urdf\"", "\"robots/gorilla2/sagittal.urdf\"");
        let lit = LitStr::new(&text, Span::call_site());
        let out = expand(quote!(spec = #lit,));
        assert!(errors(&out).is_empty(), "{out}");
        assert!(out.contains("pub struct PhaseMain"));
        // Only the URDF is a file to track.
        assert_eq!(out.matches("include_bytes").count(), 1);
    }

    #[test]
    fn the_calling_files_folder_is_the_second_place_looked_in() {
        let cx = Context {
            manifest_dir: Some(PathBuf::from("/nonexistent")),
            call_file: Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/lib.rs")),
        };
        let out = robot(quote!(path = "gorilla2/sagittal.toml"), &cx).to_string();
        assert!(errors(&out).is_empty(), "{out}");
    }

    #[test]
    fn argument_errors_name_the_offending_key() {
        assert_eq!(
            errors(&expand(quote!(pth = "robots/gorilla2/sagittal.toml"))),
            [
                "unknown argument `pth` (did you mean `path`?): robot! takes \
              `path = \"<spec file>\"` or `spec = \"<spec text>\"`, and optionally \
              `inertia = \"…\"`"
            ]
        );
        assert_eq!(
            errors(&expand(quote!(colour = "red"))),
            [
                "unknown argument `colour`: robot! takes `path = \"<spec file>\"` or \
              `spec = \"<spec text>\"`, and optionally `inertia = \"…\"`"
            ]
        );
        assert_eq!(
            errors(&expand(quote!(path = "a.toml", spec = "b"))),
            ["`spec` and `path` exclude each other: give one of them"]
        );
        assert_eq!(
            errors(&expand(quote!(path = "a.toml", path = "b.toml"))),
            ["`path` is given twice"]
        );
        assert_eq!(
            errors(&expand(quote!(
                path = "robots/gorilla2/sagittal.toml",
                inertia = "loose"
            ))),
            ["unknown inertia policy 'loose' (expected strict, as-given or balance)"]
        );
        assert_eq!(
            errors(&expand(TokenStream::new())),
            ["robot! needs `path = \"<spec file>\"` or `spec = \"<spec text>\"`"]
        );
        assert_eq!(
            errors(&expand(quote!(path = robots))),
            ["expected string literal"]
        );
    }

    #[test]
    fn a_missing_file_is_named_relative_to_the_manifest_folder() {
        assert_eq!(
            errors(&expand(quote!(path = "robots/nothing.toml"))),
            ["cannot find the robot spec `robots/nothing.toml`: \
              `$CARGO_MANIFEST_DIR/robots/nothing.toml` does not exist"]
        );
    }

    #[test]
    fn spec_errors_are_rendered_line_col_within_the_spec() {
        let text = "[robot]\nname = \"x\"\nurdf = \"robots/gorilla2/sagittal.urdf\"\n\
                    [theta]\nsymbol = \"theta\"\npassive = \"ankle\"\nrange = [-0.3, 0.3]\n\
                    [interlock]\nankle = \"theta\"\nhip_swing = \"2*theta +\"\nknee = \"theta\"\n";
        let out = expand(quote!(spec = #text));
        let errs = errors(&out);
        assert_eq!(
            errs.len(),
            1,
            "one compile_error!, its lines the spec's errors"
        );
        let lines: Vec<&str> = errs[0].lines().collect();
        assert!(lines.iter().all(|l| l.starts_with("<spec>:")), "{lines:?}");
        assert!(lines[0].starts_with("<spec>:10:"), "{lines:?}");

        // Errors found against the URDF: an unknown joint, at its key.
        let text = text.replace("\"2*theta +\"", "\"2*theta\"");
        let out = expand(quote!(spec = #text));
        let errs = errors(&out);
        assert!(
            errs[0].starts_with("<spec>:11:1: unknown joint 'knee'"),
            "{errs:?}"
        );
    }

    #[test]
    fn a_missing_urdf_of_an_inline_spec_is_shown_relative() {
        let text = "[robot]\nname = \"x\"\nurdf = \"robots/none.urdf\"\n\
                    [theta]\nsymbol = \"theta\"\npassive = \"ankle\"\nrange = [-0.3, 0.3]\n\
                    [interlock]\nankle = \"theta\"\n";
        let errs = errors(&expand(quote!(spec = #text)));
        assert_eq!(errs.len(), 1);
        assert!(
            errs[0].starts_with("<spec>: in the spec's URDF"),
            "{errs:?}"
        );
        assert!(errs[0].contains("'robots/none.urdf'"), "{errs:?}");
        assert!(!errs[0].contains(env!("CARGO_MANIFEST_DIR")), "{errs:?}");
    }

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("pth", "path"), 1);
        assert_eq!(edit_distance("spce", "spec"), 2);
        assert_eq!(edit_distance("", "spec"), 4);
        assert_eq!(closest("paths"), Some("path"));
        assert_eq!(closest("urdf"), None);
    }
}
