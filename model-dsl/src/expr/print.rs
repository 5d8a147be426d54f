//! Text and LaTeX printers. Both read the canonical tree, so equal expressions print
//! identically. Text output parses back to the same expression (see the round-trip tests).

use super::{Expr, Node, Num, Symbol};

const PREC_ADD: u8 = 1;
const PREC_MUL: u8 = 2;
const PREC_POW: u8 = 3;
const PREC_ATOM: u8 = 4;

#[derive(Clone, Copy, PartialEq)]
enum Style {
    Text,
    Latex,
    /// MATLAB / GNU Octave: the text form with `log` for `ln`.
    Matlab,
    /// Python with NumPy imported as `np`: `**`, `np.sqrt`, `np.log`.
    Python,
}

/// Plain text: `2*l1*(kwf - kwr)`, `s0^(n - 1)`, `kc/b`, `sqrt(x)`, `dot(z1)`.
pub(crate) fn text(e: &Expr) -> String {
    let mut out = String::new();
    write(e, Style::Text, 0, &mut out);
    out
}

/// A MATLAB / GNU Octave expression over scalars: `2*l1*(kwf - kwr)`, `s0^(n - 1)`,
/// `sqrt(x)`, `log(x)`. Symbols print by name: the caller checks they are variables of its
/// script (rates such as `dot(z1)` have no MATLAB form).
pub(crate) fn matlab(e: &Expr) -> String {
    let mut out = String::new();
    write(e, Style::Matlab, 0, &mut out);
    out
}

/// A Python expression with NumPy imported as `np`: `s0**(n - 1)`, `np.sqrt(x)`,
/// `np.log(x)`. Rationals print as `1/2`, which is true division in Python 3. Symbols print
/// by name, as for [`matlab`].
pub(crate) fn python(e: &Expr) -> String {
    let mut out = String::new();
    write(e, Style::Python, 0, &mut out);
    out
}

/// The name of an elementary function in `style`.
fn func_name(f: super::Func, style: Style) -> String {
    let base = match (f, style) {
        (super::Func::Ln, Style::Matlab | Style::Python) => "log",
        _ => f.name(),
    };
    match style {
        Style::Text | Style::Matlab => base.to_string(),
        Style::Latex => format!("\\{base}"),
        Style::Python => format!("np.{base}"),
    }
}

/// LaTeX math (amsmath): `2 l_{1} \left(k_{wf} - k_{wr}\right)`.
pub(crate) fn latex(e: &Expr) -> String {
    let mut out = String::new();
    write(e, Style::Latex, 0, &mut out);
    out
}

/// LaTeX for a symbol: greek names become commands, a trailing part becomes a subscript
/// (`phi1` → `\phi_{1}`, `kwf` → `k_{wf}`, `Ix1` → `I_{x1}`, `dot(z1)` → `\dot{z}_{1}`).
pub(crate) fn latex_symbol(s: &Symbol) -> String {
    let (head, sub) = split_latex_name(&s.name);
    let head = match s.order {
        0 => head,
        1 => format!("\\dot{{{head}}}"),
        2 => format!("\\ddot{{{head}}}"),
        k => format!("{head}^{{({k})}}"),
    };
    match sub {
        Some(sub) => format!("{head}_{{{sub}}}"),
        None => head,
    }
}

const GREEK: [&str; 24] = [
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega", "varphi",
];

fn greek(word: &str) -> Option<String> {
    if GREEK.contains(&word) {
        return Some(format!("\\{word}"));
    }
    let lower = word.to_ascii_lowercase();
    let capital = word.chars().next().is_some_and(|c| c.is_ascii_uppercase());
    if capital && GREEK.contains(&lower.as_str()) && word[1..] == lower[1..] {
        let mut cap = lower.clone();
        cap[..1].make_ascii_uppercase();
        return Some(format!("\\{cap}"));
    }
    None
}

fn split_latex_name(name: &str) -> (String, Option<String>) {
    let name = name.trim_start_matches("r#");
    if let Some((head, sub)) = name.split_once('_') {
        return (
            greek(head).unwrap_or_else(|| head.to_string()),
            Some(latex_sub(sub)),
        );
    }
    if let Some(g) = greek(name) {
        return (g, None);
    }
    for word in GREEK.iter().rev() {
        if let Some(rest) = name.strip_prefix(word)
            && !rest.is_empty()
        {
            return (format!("\\{word}"), Some(latex_sub(rest)));
        }
    }
    let mut chars = name.chars();
    let first = chars.next().map(String::from).unwrap_or_default();
    let rest: String = chars.collect();
    if rest.is_empty() {
        (first, None)
    } else {
        (first, Some(latex_sub(&rest)))
    }
}

fn latex_sub(sub: &str) -> String {
    greek(sub).unwrap_or_else(|| sub.replace('_', "\\_"))
}

fn open(style: Style) -> &'static str {
    if style == Style::Latex {
        "\\left("
    } else {
        "("
    }
}

fn close(style: Style) -> &'static str {
    if style == Style::Latex {
        "\\right)"
    } else {
        ")"
    }
}

fn write_wrapped(e: &Expr, style: Style, parent: u8, out: &mut String) {
    if precedence(e) < parent {
        out.push_str(open(style));
        write(e, style, 0, out);
        out.push_str(close(style));
    } else {
        write(e, style, parent, out);
    }
}

fn precedence(e: &Expr) -> u8 {
    match e.node() {
        Node::Num(n) => match n {
            _ if n.is_negative() => PREC_MUL,
            _ if n.as_rational().is_some_and(|(_, d)| d != 1) => PREC_MUL,
            _ => PREC_ATOM,
        },
        Node::Sym(_) | Node::Fn(..) => PREC_ATOM,
        Node::Add(_) => PREC_ADD,
        Node::Mul(_) => PREC_MUL,
        Node::Pow(_, x) => match x.as_num() {
            Some(n) if n == Num::rational(1, 2) => PREC_ATOM,
            Some(n) if n.is_negative() => PREC_MUL,
            _ => PREC_POW,
        },
    }
}

fn write_num(n: Num, style: Style, out: &mut String) {
    match (style, n.as_rational()) {
        (Style::Latex, Some((p, q))) if q != 1 => {
            if p < 0 {
                out.push('-');
            }
            out.push_str(&format!("\\frac{{{}}}{{{q}}}", p.abs()));
        }
        _ => out.push_str(&n.to_string()),
    }
}

fn write(e: &Expr, style: Style, _parent: u8, out: &mut String) {
    match e.node() {
        Node::Num(n) => write_num(*n, style, out),
        Node::Sym(s) => match style {
            Style::Text | Style::Matlab | Style::Python => out.push_str(&s.to_string()),
            Style::Latex => out.push_str(&latex_symbol(s)),
        },
        Node::Add(ts) => {
            // The constant term, stored first, prints last: `n - 1`.
            let ordered: Vec<&Expr> = match ts[0].as_num() {
                Some(_) => ts[1..].iter().chain(std::iter::once(&ts[0])).collect(),
                None => ts.iter().collect(),
            };
            for (i, t) in ordered.into_iter().enumerate() {
                let (c, _) = t.split_coefficient();
                if i == 0 {
                    write_wrapped(t, style, PREC_ADD, out);
                } else if c.is_negative() {
                    out.push_str(" - ");
                    write_wrapped(&t.neg(), style, PREC_MUL, out);
                } else {
                    out.push_str(" + ");
                    write_wrapped(t, style, PREC_ADD, out);
                }
            }
        }
        Node::Mul(_) | Node::Pow(..) => write_product(e, style, out),
        Node::Fn(f, a) => {
            out.push_str(&func_name(*f, style));
            out.push_str(open(style));
            write(a, style, 0, out);
            out.push_str(close(style));
        }
    }
}

/// A product split into sign, numerator and denominator factors.
fn write_product(e: &Expr, style: Style, out: &mut String) {
    let (coeff, rest) = e.split_coefficient();
    let factors: Vec<Expr> = match rest.node() {
        Node::Mul(fs) => fs.to_vec(),
        _ => vec![rest.clone()],
    };
    let mut numer: Vec<Expr> = Vec::new();
    let mut denom: Vec<Expr> = Vec::new();
    let magnitude = coeff.abs();
    let (cn, cd) = match magnitude.as_rational() {
        Some(pq) => pq,
        None => {
            numer.push(Expr::num(magnitude));
            (1, 1)
        }
    };
    if cn != 1 {
        numer.insert(0, Expr::int(cn));
    }
    if cd != 1 {
        denom.push(Expr::int(cd));
    }
    for f in factors {
        let (b, x) = f.split_power();
        match x.as_num() {
            Some(n) if n.is_negative() => denom.push(Expr::pow(b, Expr::num(n.neg()))),
            _ => numer.push(f),
        }
    }
    if coeff.is_negative() {
        out.push('-');
    }
    let write_list = |list: &[Expr], out: &mut String| {
        for (i, f) in list.iter().enumerate() {
            if i > 0 {
                out.push_str(if style == Style::Latex { " " } else { "*" });
            }
            write_factor(f, style, out);
        }
    };
    if style == Style::Latex && !denom.is_empty() {
        out.push_str("\\frac{");
        if numer.is_empty() {
            out.push('1');
        }
        write_list(&numer, out);
        out.push_str("}{");
        write_list(&denom, out);
        out.push('}');
        return;
    }
    if numer.is_empty() {
        out.push('1');
    }
    write_list(&numer, out);
    if !denom.is_empty() {
        out.push('/');
        if denom.len() > 1 {
            out.push('(');
            write_list(&denom, out);
            out.push(')');
        } else {
            write_factor(&denom[0], style, out);
        }
    }
}

/// One factor of a product: `x^e`, `sqrt(x)`, or a parenthesized sum.
fn write_factor(f: &Expr, style: Style, out: &mut String) {
    match f.node() {
        Node::Pow(b, x) if x.as_num() == Some(Num::rational(1, 2)) => {
            match style {
                Style::Text | Style::Matlab => out.push_str("sqrt("),
                Style::Python => out.push_str("np.sqrt("),
                Style::Latex => out.push_str("\\sqrt{"),
            }
            write(b, style, 0, out);
            out.push_str(if style == Style::Latex { "}" } else { ")" });
        }
        Node::Pow(b, x) => {
            write_wrapped(b, style, PREC_ATOM, out);
            out.push_str(if style == Style::Python { "**" } else { "^" });
            if style == Style::Latex {
                out.push('{');
                write(x, style, 0, out);
                out.push('}');
            } else {
                write_wrapped(x, style, PREC_ATOM, out);
            }
        }
        _ => write_wrapped(f, style, PREC_MUL + 1, out),
    }
}

/// MathML Core presentation markup of `e`, without the `<math>` element: the LaTeX
/// form's structure (fractions, powers, roots, subscripts, dots over rates) in `<mrow>`,
/// `<mfrac>`, `<msup>`, `<msqrt>`, `<msub>`, `<mover>`. Names are escaped for XML
/// ([`crate::embed::xml`]): a model's names are untrusted text.
pub(crate) fn mathml(e: &Expr) -> String {
    let mut out = String::new();
    mathml_write(e, &mut out);
    out
}

/// A symbol in MathML: `phi1` → φ with subscript 1, `dot(z1)` → ż₁ (a dot over z).
pub(crate) fn mathml_symbol(s: &Symbol) -> String {
    let (head, sub) = split_latex_name(&s.name);
    let plain = |t: &str| -> String {
        let t = t.replace("\\_", "_");
        match t.strip_prefix('\\') {
            Some(word) => greek_letter(word).map_or_else(|| crate::embed::xml(word), String::from),
            None => crate::embed::xml(&t),
        }
    };
    let head = format!("<mi>{}</mi>", plain(&head));
    let head = match s.order {
        0 => head,
        1 => format!("<mover accent=\"true\">{head}<mo>˙</mo></mover>"),
        2 => format!("<mover accent=\"true\">{head}<mo>¨</mo></mover>"),
        k => format!("<msup>{head}<mrow><mo>(</mo><mn>{k}</mn><mo>)</mo></mrow></msup>"),
    };
    match sub {
        Some(sub) => format!("<msub>{head}<mi>{}</mi></msub>", plain(&sub)),
        None => head,
    }
}

/// The letter of a Greek name (`phi` → φ, `Omega` → Ω), as [`GREEK`] lists them.
fn greek_letter(word: &str) -> Option<&'static str> {
    const LOWER: [&str; 24] = [
        "α", "β", "γ", "δ", "ε", "ζ", "η", "θ", "ι", "κ", "λ", "μ", "ν", "ξ", "π", "ρ", "σ", "τ",
        "υ", "ϕ", "χ", "ψ", "ω", "φ",
    ];
    const UPPER: [&str; 24] = [
        "Α", "Β", "Γ", "Δ", "Ε", "Ζ", "Η", "Θ", "Ι", "Κ", "Λ", "Μ", "Ν", "Ξ", "Π", "Ρ", "Σ", "Τ",
        "Υ", "Φ", "Χ", "Ψ", "Ω", "Φ",
    ];
    if let Some(k) = GREEK.iter().position(|g| *g == word) {
        return Some(LOWER[k]);
    }
    let lower = word.to_ascii_lowercase();
    GREEK.iter().position(|g| *g == lower).map(|k| UPPER[k])
}

fn mathml_parens(e: &Expr, out: &mut String) {
    out.push_str("<mrow><mo>(</mo>");
    mathml_write(e, out);
    out.push_str("<mo>)</mo></mrow>");
}

fn mathml_wrapped(e: &Expr, parent: u8, out: &mut String) {
    if precedence(e) < parent {
        mathml_parens(e, out);
    } else {
        mathml_write(e, out);
    }
}

fn mathml_num(n: Num, out: &mut String) {
    if n.is_negative() {
        out.push_str("<mo>−</mo>");
    }
    let n = n.abs();
    match n.as_rational() {
        Some((p, q)) if q != 1 => out.push_str(&format!("<mfrac><mn>{p}</mn><mn>{q}</mn></mfrac>")),
        _ => out.push_str(&format!("<mn>{n}</mn>")),
    }
}

fn mathml_write(e: &Expr, out: &mut String) {
    match e.node() {
        Node::Num(n) => mathml_num(*n, out),
        Node::Sym(s) => out.push_str(&mathml_symbol(s)),
        Node::Add(ts) => {
            out.push_str("<mrow>");
            let ordered: Vec<&Expr> = match ts[0].as_num() {
                Some(_) => ts[1..].iter().chain(std::iter::once(&ts[0])).collect(),
                None => ts.iter().collect(),
            };
            for (i, t) in ordered.into_iter().enumerate() {
                let (c, _) = t.split_coefficient();
                if i == 0 {
                    mathml_wrapped(t, PREC_ADD, out);
                } else if c.is_negative() {
                    out.push_str("<mo>−</mo>");
                    mathml_wrapped(&t.neg(), PREC_MUL, out);
                } else {
                    out.push_str("<mo>+</mo>");
                    mathml_wrapped(t, PREC_ADD, out);
                }
            }
            out.push_str("</mrow>");
        }
        Node::Mul(_) | Node::Pow(..) => mathml_product(e, out),
        Node::Fn(f, a) => {
            out.push_str(&format!("<mrow><mi>{}</mi><mo>&#x2061;</mo>", f.name()));
            mathml_parens(a, out);
            out.push_str("</mrow>");
        }
    }
}

/// A product: sign, then numerator over denominator (`<mfrac>`) as in LaTeX.
fn mathml_product(e: &Expr, out: &mut String) {
    let (coeff, rest) = e.split_coefficient();
    let factors: Vec<Expr> = match rest.node() {
        Node::Mul(fs) => fs.to_vec(),
        _ => vec![rest.clone()],
    };
    let (mut numer, mut denom): (Vec<Expr>, Vec<Expr>) = (Vec::new(), Vec::new());
    let magnitude = coeff.abs();
    let (cn, cd) = match magnitude.as_rational() {
        Some(pq) => pq,
        None => {
            numer.push(Expr::num(magnitude));
            (1, 1)
        }
    };
    if cn != 1 {
        numer.insert(0, Expr::int(cn));
    }
    if cd != 1 {
        denom.push(Expr::int(cd));
    }
    for f in factors {
        let (b, x) = f.split_power();
        match x.as_num() {
            Some(n) if n.is_negative() => denom.push(Expr::pow(b, Expr::num(n.neg()))),
            _ => numer.push(f),
        }
    }
    let list = |list: &[Expr], out: &mut String| {
        out.push_str("<mrow>");
        if list.is_empty() {
            out.push_str("<mn>1</mn>");
        }
        for (i, f) in list.iter().enumerate() {
            if i > 0 {
                out.push_str("<mo>&#x2062;</mo>");
            }
            mathml_factor(f, out);
        }
        out.push_str("</mrow>");
    };
    out.push_str("<mrow>");
    if coeff.is_negative() {
        out.push_str("<mo>−</mo>");
    }
    if denom.is_empty() {
        list(&numer, out);
    } else {
        out.push_str("<mfrac>");
        list(&numer, out);
        list(&denom, out);
        out.push_str("</mfrac>");
    }
    out.push_str("</mrow>");
}

fn mathml_factor(f: &Expr, out: &mut String) {
    match f.node() {
        Node::Pow(b, x) if x.as_num() == Some(Num::rational(1, 2)) => {
            out.push_str("<msqrt>");
            mathml_write(b, out);
            out.push_str("</msqrt>");
        }
        Node::Pow(b, x) => {
            out.push_str("<msup>");
            match b.node() {
                Node::Sym(_) | Node::Num(_) if precedence(b) == PREC_ATOM => mathml_write(b, out),
                _ => mathml_parens(b, out),
            }
            out.push_str("<mrow>");
            mathml_write(x, out);
            out.push_str("</mrow></msup>");
        }
        _ => mathml_wrapped(f, PREC_MUL + 1, out),
    }
}

#[cfg(test)]
mod tests {
    use super::{latex, text};
    use crate::expr::Expr;

    /// A product's sign comes from its coefficient, whatever the coefficient's kind.
    #[test]
    fn negative_coefficients_keep_their_sign() {
        let x = Expr::var("x");
        assert_eq!(text(&x.neg()), "-x");
        assert_eq!(
            text(&Expr::mul([Expr::rational(-3, 2), x.clone()])),
            "-3*x/2"
        );
        assert_eq!(text(&Expr::mul([Expr::float(-0.5), x.clone()])), "-0.5*x");
        assert_eq!(latex(&x.neg()), "-x");
        assert_eq!(text(&Expr::mul([Expr::rational(3, 2), x])), "3*x/2");
    }
}
