//! The review page (`Format::Html`): its snapshot for the planter; every nonzero entry of
//! every matrix with its MathML, unit and model lines whose terms mention the entry's row
//! and column; no reference out of the file; hostile model text kept as text; `tidy`
//! clean; rendered by headless Chromium (`--dump-dom`, `--screenshot`); the 1000-mass
//! chain's page under 5 MB. `tidy` and `chromium` are Debian packages installed by
//! `.ci/run`; without them the tests fail under CI (`CI` set) and, on a developer's
//! machine, say so and pass.

use model_dsl::matrices::MATRICES;
use model_dsl::output::{Format, render};
use model_dsl::{Derivation, ParamValues, derive_source};
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../../tests/support/chain.rs"]
mod chain;

const PLANTER: &str = "models/shallot_planter.sdm";

/// The model at `path` (relative to the workspace root), derived under that name: the
/// page names its file as given, the same on every machine.
fn derived(path: &str) -> Derivation {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join(path)).unwrap();
    derive_source(path, &text).unwrap()
}

fn page(der: &Derivation) -> String {
    render(der, &ParamValues::new(), Format::Html).unwrap()
}

/// Whether `tool` runs; if not, fails under CI and passes (saying so) elsewhere.
fn have(tool: &str, arg: &str) -> bool {
    if Command::new(tool).arg(arg).output().is_ok() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{tool} not found under CI: .ci/run must install it"
    );
    eprintln!("{tool} not found: check skipped (apt-get install {tool})");
    false
}

/// `html` in a fresh file of its own.
fn written(html: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("symdyn-html-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("page.html");
    std::fs::write(&path, html).unwrap();
    path
}

/// `tidy -errors -q`: what it reports (nothing for a clean page).
fn tidy_errors(html: &str, name: &str) -> Option<String> {
    if !have("tidy", "-v") {
        return None;
    }
    let o = Command::new("tidy")
        .args(["-errors", "-q"])
        .arg(written(html, name))
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&o.stderr).into_owned();
    Some(if o.status.code() == Some(2) || report.contains("Error") {
        report
    } else {
        String::new()
    })
}

/// The text between `<tr id="ID"` and its `</tr>`.
fn row<'a>(html: &'a str, id: &str) -> Option<&'a str> {
    let start = html.find(&format!("<tr id=\"{id}\""))?;
    let end = start + html[start..].find("</tr>")?;
    Some(&html[start..end])
}

/// The identifiers of a term's text (`1/2*k*(x1 - u)^2` → `k`, `x1`, `u`).
fn identifiers(text: &str) -> Vec<&str> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .collect()
}

#[test]
fn planter_page() {
    let der = derived(PLANTER);
    let html = page(&der);
    insta::assert_snapshot!("shallot_planter_html", html);
    assert_eq!(html, page(&der), "the page is deterministic");
}

/// Every nonzero entry of every matrix of the table: its row has the MathML of the entry,
/// its unit, and at least one cited line; every line it cites starts a stated term whose
/// text names the entry's row and column (or declares `force u … on x`).
#[test]
fn every_entry_has_its_mathml_unit_and_model_lines() {
    let der = derived(PLANTER);
    let html = page(&der);
    let model = &der.model;
    let units = model.units.as_ref().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(PLANTER),
    )
    .unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut checked = 0;
    for spec in &MATRICES {
        for (i, j, _) in der.lin.matrix(spec.kind).nonzeros() {
            let (r, c) = (spec.rows.name(model, i), spec.cols.name(model, j));
            let id = if spec.cols.size(1, 1) == 1 && c.is_empty() {
                format!("{}-{r}", spec.symbol)
            } else {
                format!("{}-{r}-{c}", spec.symbol)
            };
            let tr = row(&html, &id).unwrap_or_else(|| panic!("no row {id}"));
            assert!(tr.contains("<math>"), "{id}: no MathML");
            let unit = units.entry(spec, i, j).unwrap().to_string();
            assert!(
                tr.contains(&format!("<td>{unit}</td>")),
                "{id}: unit {unit} missing: {tr}"
            );
            let cited: Vec<usize> = tr
                .split("data-lines=\"")
                .skip(1)
                .map(|s| s.split('-').next().unwrap().parse().unwrap())
                .collect();
            assert!(!cited.is_empty(), "{id}: no model line");
            let once: std::collections::BTreeSet<&usize> = cited.iter().collect();
            assert_eq!(
                once.len(),
                cited.len(),
                "{id}: a line cited twice: {cited:?}"
            );
            for line in cited {
                let term = model.terms.iter().any(|t| {
                    let words = identifiers(&t.expr.to_string()).join(" ");
                    let names: Vec<&str> = words.split(' ').collect();
                    t.span.start().line == line
                        && names.contains(&r)
                        && (c.is_empty() || names.contains(&c))
                });
                let declared = identifiers(lines[line - 1]);
                let force = declared.first() == Some(&"force")
                    && declared.get(1) == Some(&c)
                    && declared.ends_with(&[r]);
                assert!(term || force, "{id}: line {line} holds no term of {r}, {c}");
                assert!(tr.contains(&format!("{PLANTER}:{line}")), "{id}: FILE:LINE");
            }
            checked += 1;
        }
    }
    // M 8, C 18, K 18, E0 and E1 with the wheels and the head, G 3: every one checked.
    assert!(checked > 60, "{checked}");
}

/// Only `#anchor` links, each to an id of the page; no URL, no external source.
#[test]
fn no_reference_leaves_the_page() {
    let html = page(&derived(PLANTER));
    for bad in [
        "http://", "https://", "src=", "url(", "@import", "<script", "<link", "<img",
    ] {
        assert!(!html.contains(bad), "{bad}");
    }
    let ids: Vec<&str> = html
        .split(" id=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    let hrefs: Vec<&str> = html
        .split("href=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert!(hrefs.len() > 100, "{}", hrefs.len());
    for h in hrefs {
        let target = h
            .strip_prefix('#')
            .unwrap_or_else(|| panic!("external href {h}"));
        assert!(ids.contains(&target), "no id {target}");
    }
}

/// Model text that would end an element, open a tag or start an entity stays text.
#[test]
fn hostile_model_text_stays_text() {
    let text = "//! </script><script>alert(1)</script> & &amp; \"><img src=x onerror=alert(2)>\n\
        model hostile;\n\
        /// mass \"><img src=x onerror=alert(3)> ' & </td></tr></table>\n\
        param m = 2 [kg];\n\
        /// </style><!-- & -->\n\
        param k = 800 [N/m];\n\
        /// \"'><svg onload=alert(4)>\n\
        coord x [m];\n\
        /// ]]></math>&lt;\n\
        input y [m];\n\
        T = 1/2*m*dot(x)^2;\nV = 1/2*k*(x - y)^2;\n";
    let der = derive_source("a\"><img src=x>&.sdm", text).unwrap();
    let html = page(&der);
    for bad in [
        "<script",
        "<img",
        "<svg onload",
        "</style><",
        "<!--",
        "</math>&",
    ] {
        assert!(!html.contains(bad), "{bad} in the page");
    }
    // Every `&` starts an entity, every tag is one the printer writes.
    for (k, _) in html.match_indices('&') {
        let rest = &html[k..];
        assert!(
            [
                "&amp;", "&lt;", "&gt;", "&quot;", "&apos;", "&#x2061;", "&#x2062;"
            ]
            .iter()
            .any(|e| rest.starts_with(e)),
            "bare & at {}",
            &rest[..rest.len().min(20)]
        );
    }
    assert!(html.contains("&lt;/script&gt;&lt;script&gt;alert(1)"));
    assert!(html.contains("a&quot;&gt;&lt;img src=x&gt;&amp;.sdm"));
    if let Some(errors) = tidy_errors(&html, "hostile") {
        assert_eq!(errors, "", "tidy");
    }
}

#[test]
fn tidy_reports_no_errors() {
    if let Some(errors) = tidy_errors(&page(&derived(PLANTER)), "planter") {
        assert_eq!(errors, "", "tidy");
    }
    if let Some(errors) = tidy_errors(&page(&derived("models/quarter_car.sdm")), "quarter") {
        assert_eq!(errors, "", "tidy");
    }
}

/// Headless Chromium renders the page: the DOM it builds holds every entry's row and its
/// MathML elements, and it takes a screenshot.
#[test]
fn chromium_renders_the_page() {
    if !have("chromium", "--version") {
        return;
    }
    let der = derived(PLANTER);
    let path = written(&page(&der), "chromium");
    let chromium = |extra: &str| {
        Command::new("chromium")
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--window-size=1400,3000",
                extra,
            ])
            .arg(format!("file://{}", path.display()))
            .output()
            .unwrap()
    };
    let dom = String::from_utf8(chromium("--dump-dom").stdout).unwrap();
    for spec in &MATRICES {
        let n = der.lin.matrix(spec.kind).nnz();
        let rows = dom.matches(&format!("<tr id=\"{}-", spec.symbol)).count();
        assert_eq!(rows, n, "{}: rendered rows", spec.symbol);
    }
    assert!(
        dom.contains("<math display=\"block\""),
        "no MathML in the DOM"
    );
    assert!(
        dom.contains("<mfrac>") && dom.contains("<msub>"),
        "MathML elements parsed"
    );
    assert!(dom.contains("<svg class=\"sparsity\""), "no SVG in the DOM");
    let png = path.with_file_name("page.png");
    let o = chromium(&format!("--screenshot={}", png.display()));
    let bytes = std::fs::read(&png)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        bytes.len() > 50_000,
        "a blank screenshot? {} bytes",
        bytes.len()
    );
}

/// Above 100 coordinates entries are listed compactly: the 1000-mass chain's page holds
/// every entry and stays under 5 MB.
#[test]
fn a_thousand_mass_chain_page_is_bounded() {
    let der = derive_source("chain_1000.sdm", &chain::chain_text(1000)).unwrap();
    let html = page(&der);
    assert!(html.len() < 5_000_000, "{} bytes", html.len());
    for spec in &MATRICES {
        let rows = html.matches(&format!("<tr id=\"{}-", spec.symbol)).count();
        assert_eq!(
            rows,
            der.lin.matrix(spec.kind).nnz(),
            "{}: every entry listed",
            spec.symbol
        );
    }
    assert!(row(&html, "K-x500-x501").unwrap().contains("href=\"#L"));
}

/// The MathML of entries: fractions, powers, roots, subscripts, Greek letters, dots.
#[test]
fn entries_in_mathml() {
    let m = |text: &str| model_dsl::output::mathml(&model_dsl::parse_expr_str(text).unwrap());
    assert_eq!(
        m("kwf/2"),
        "<math><mrow><mfrac><mrow><msub><mi>k</mi><mi>wf</mi></msub></mrow><mrow><mn>2</mn></mrow></mfrac></mrow></math>"
    );
    assert_eq!(m("phi1"), "<math><msub><mi>ϕ</mi><mi>1</mi></msub></math>");
    assert_eq!(
        m("dot(z1)"),
        "<math><msub><mover accent=\"true\"><mi>z</mi><mo>˙</mo></mover><mi>1</mi></msub></math>"
    );
    assert!(
        m("sqrt(x)").contains("<msqrt><mi>x</mi></msqrt>"),
        "{}",
        m("sqrt(x)")
    );
    let cube = m("k*(d - L)^3");
    assert!(
        cube.contains("<msup><mrow><mo>(</mo>") && cube.contains("<mrow><mn>3</mn></mrow></msup>"),
        "{cube}"
    );
    assert!(m("a - b").contains("<mo>−</mo>"), "{}", m("a - b"));
}
