//! Generates the FMU's `documentation/index.html` from the same variable table as
//! modelDescription.xml ([`crate::variables`]), plus the model equations (a rendering of
//! shared MODEL.md sections 1-4, the contract between the paper, the FMU and its tests).
//!
//! It uses only `crate::variables`, `crate::model_description` (the attribute spellings) and std,
//! because the xtask (build_fmu.rs) includes all three with `#[path]` without depending on the
//! FMU crate.

use crate::model_description::{causality, initial, variability};
use crate::variables::{Var, VarType, ENUMERATIONS, UNITS, VARIABLES};
use std::fmt::Write as _;

/// The complete, self-contained HTML page (deterministic: same table, same bytes).
pub fn documentation_html(model_identifier: &str, guid: &str) -> String {
    let mut h = String::with_capacity(64 * 1024);
    let title = format!("{} - FMI 2.0 FMU", esc(model_identifier));
    let _ = write!(
        h,
        r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ font-family: sans-serif; max-width: 72em; margin: 2em auto; padding: 0 1em; line-height: 1.45; color: #222; }}
pre {{ background: #f5f5f5; border: 1px solid #ddd; padding: 0.6em 0.9em; overflow-x: auto; }}
code, pre {{ font-family: monospace; }}
table {{ border-collapse: collapse; margin: 0.8em 0; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }}
th {{ background: #eee; }}
td.num {{ text-align: right; font-family: monospace; white-space: nowrap; }}
.small {{ font-size: 0.9em; color: #555; }}
</style>
</head>
<body>
<h1>{title}</h1>
<p>Hydraulic actuator with piston-cylinder friction (elastic, viscous and pressure terms) and exact
stick-slip, after the paper <em>"Effect of friction on the dynamic response of an actuator"</em>.
All quantities are SI; pressures are gauge pressures in Pa.</p>
<p class="small">modelIdentifier <code>{mi}</code>, guid <code>{guid}</code>.
This page and modelDescription.xml are generated from the same variable table.</p>
<ul>
<li><a href="#friction">1. Friction at the piston-cylinder interface</a></li>
<li><a href="#stickslip">2. Stick-slip: exact, no smoothing</a></li>
<li><a href="#mechanics">3. Mechanics and hydraulics</a></li>
<li><a href="#linear">4. Linear analysis</a></li>
<li><a href="#variables">5. Variables</a></li>
</ul>
"##,
        title = title,
        mi = esc(model_identifier),
        guid = esc(guid),
    );
    h.push_str(EQUATIONS_HTML);
    variables_section(&mut h);
    h.push_str("</body>\n</html>\n");
    h
}

/// Sections 1-4 of the model (MODEL.md), hand-written HTML.
const EQUATIONS_HTML: &str = r##"
<h2 id="friction">1. Friction at the piston-cylinder interface</h2>
<p>Three components (paper eq. 1): an elastic/contact term <code>F_e</code>, a viscous shear term
<code>F_s</code> and a pressure term <code>F_p</code> caused by the leakage flow through the clearance:</p>
<pre>
F_T = F_e + F_s + F_p            (F_T &gt; 0 resists motion in +x)

F_p = gamma * A_p * dp,          dp = p1 - p2   (pressure across the piston)
</pre>
<p><code>F_p</code> has no sign(v): it acts at rest too. Geometric formulas of the paper (clearance
radius ratio <code>k = R_i/R_o &lt; 1</code>, land length <code>L</code>, oil dynamic viscosity
<code>mu_oil</code>), used when <code>use_geometry</code> is on:</p>
<pre>
A_p   = pi * R_i^2
delta = 2*pi*mu_oil*L / ln(1/k)                        (Couette shear, N s/m)
gamma = k^2 + (1 - k^2) / (2*k*ln k)                   (as printed; -0.0397 at k = 0.98)
G_L   = pi/(8*mu_oil*L) * ( R_o^4 - R_i^4 - (R_o^2 - R_i^2)^2 / ln(R_o/R_i) )
                                                       (leakage conductance, m^3/(s Pa))
</pre>
<p>Selectable friction laws (paper Table 1 and eq. 1-3), parameter <code>friction_model</code>;
<code>s = sign(v)</code>:</p>
<table>
<tr><th>value</th><th>name</th><th>F_T while sliding</th><th>static limit</th></tr>
<tr><td class="num">1</td><td>visco_elastic (eq. 1, case a)</td><td><code>(F0*s + delta*v)*exp(-xi*|v|) + F_p</code></td><td>F0</td></tr>
<tr><td class="num">2</td><td>ideal_viscous (eq. 2, case c), <strong>default</strong></td><td><code>F0*exp(-xi*|v|)*s + delta*v + F_p</code></td><td>F0</td></tr>
<tr><td class="num">3</td><td>linearized (eq. 3)</td><td><code>F0*s + (delta - xi*F0)*v + F_p</code></td><td>F0</td></tr>
<tr><td class="num">4</td><td>dry (case d)</td><td><code>F0*exp(-xi*|v|)*s</code></td><td>F0</td></tr>
<tr><td class="num">5</td><td>pressure_only ("sliding friction only")</td><td><code>F_p</code></td><td>0</td></tr>
<tr><td class="num">6</td><td>viscous_pressure (constrained metallic contact, F0 = 0, case e)</td><td><code>delta*v + F_p</code></td><td>0</td></tr>
</table>
<p><code>F_e</code> is the term with <code>F0</code>, <code>F_s</code> the term with <code>delta</code>:
in law 1 both carry the exponential (<code>F_e = F0*s*exp(-xi|v|)</code>,
<code>F_s = delta*v*exp(-xi|v|)</code>); in law 3 <code>F_e = F0*s - xi*F0*v</code>,
<code>F_s = delta*v</code>. Law 4 has no <code>F_p</code> (dry contact only); components a law lacks
are 0.</p>

<h2 id="stickslip">2. Stick-slip: exact, no smoothing</h2>
<p>At <code>v = 0</code> the sign term is set-valued. The model is a hybrid automaton with
<code>mode</code> in {+1 forward, 0 stuck, -1 backward}.</p>
<p><code>F_net</code> is every force on the piston except the contact/viscous friction, evaluated at
<code>v = 0</code>:</p>
<pre>
F_net = A_p*dp - F_p - K_o*x + F_ext  =  mu*dp - K_o*x + F_ext,      mu = A_p*(1 - gamma)
</pre>
<ul>
<li><strong>Stuck:</strong> <code>v = 0</code> and <code>a = 0</code> exactly, <code>x</code> frozen;
<code>F_e = F_net</code> (the reaction), <code>F_s = 0</code>. It stays stuck while
<code>|F_net| &lt;= static limit</code>; it breaks away (a state event) when <code>|F_net|</code>
exceeds it, in the direction of <code>F_net</code>.</li>
<li><strong>Sliding:</strong> when <code>v</code> crosses zero (a state event) it sticks if
<code>|F_net| &lt;= static limit</code> there, else it reverses at once.</li>
<li>Events are located inside <code>fmi2DoStep</code> to the solver's precision; after an event
<code>v</code> is set to exactly 0 and the integrator restarts. A mode change at a communication
point caused by a jump of an input is decided before integrating. Zeno chattering (many events in a
vanishing interval) is guarded against: the piston stays stuck.</li>
<li>Laws 5 and 6 have no static limit: <code>mode</code> is simply <code>sign(v)</code>.</li>
</ul>

<h2 id="mechanics">3. Mechanics and hydraulics</h2>
<p>Equation of motion (paper eq. 4 and 13 combined; <code>K_o</code> and <code>c</code> are the
optional load spring and damper):</p>
<pre>
M*a = A_p*dp - F_T - c*v - K_o*x + F_ext,        a = dv/dt,  v = dx/dt
</pre>
<p>Ports: supply <code>p_s</code> into chamber 1 through resistance <code>R1</code>, chamber 2 to
return <code>p_o</code> through <code>R2</code>, internal leakage <code>q_L = G_L*dp</code> from
chamber 1 to chamber 2 (paper eq. 8-12, corrected: flow = area &times; velocity).</p>
<h3>Incompressible (the paper's case, <code>compressible = false</code>): states x, v</h3>
<pre>
dp = (dps - (R1 + R2)*A_p*v) / (1 + (R1 + R2)*G_L),       dps = p_s - p_o
q1 = A_p*v + q_L = q2,     p1 = p_s - R1*q1,     p2 = p_o + R2*q1
</pre>
<p>With <code>R1 = R2 = 0</code> this is the pure pressure-driven mass-spring-damper of paper eq. 4.</p>
<h3>Compressible extension (<code>compressible = true</code>): states x, v, p1, p2</h3>
<p><code>x = 0</code> is mid-stroke; chamber volumes
<code>V1 = V_dead + A_p*(stroke/2 + x)</code>, <code>V2 = V_dead + A_p*(stroke/2 - x)</code>:</p>
<pre>
q1 = (p_s - p1)/R1,     q2 = (p2 - p_o)/R2,     q_L = G_L*(p1 - p2)

dp1/dt = beta_e/V1 * (q1 - q_L - A_p*v)
dp2/dt = beta_e/V2 * (q_L - q2 + A_p*v)
</pre>
<p>This system is stiff (eigenvalues near -2e5 and -8e4 1/s with the defaults) and is integrated
with a stiff-capable (implicit) method. It requires <code>R1, R2 &gt; 0</code> and end stops.</p>
<h3>End stops</h3>
<p>With <code>end_stops = true</code> (always on when compressible): <code>|x| &lt;= stroke/2</code>;
reaching a stop is a state event, the impact is inelastic (<code>v := 0</code>), and the piston
stays at the stop while the net force pushes into it.</p>

<h2 id="linear">4. Linear analysis (paper eq. 5-7 and 16-25, rederived)</h2>
<p>Effective damping at <code>v = 0</code>, with the hydraulic damping <code>c_h</code>:</p>
<pre>
c_h = mu*(R1 + R2)*A_p / (1 + (R1 + R2)*G_L)
D   = c + c_h + delta - xi*F0                    (stable iff D &gt; 0)
</pre>
<ul>
<li>First-order velocity model (<code>K_o = 0</code>):
<pre>
tau1 = M/D
K1   = mu / ((1 + (R1+R2)*G_L)*D)      (m/s per Pa of dps)
K2   = 1/D                             (m/s per N of F0)
</pre></li>
<li>Second-order (<code>K_o &gt; 0</code>):
<pre>
omega_n = sqrt(K_o/M),      zeta = D / (2*sqrt(K_o*M))
</pre></li>
<li>Critical lag and breakaway supply differential from rest:
<pre>
xi_cr   = (c + c_h + delta)/F0
dps_min = F0*(1 + (R1+R2)*G_L)/mu
</pre></li>
</ul>
<p>Where a figure is undefined (no spring, <code>F0 = 0</code>) it is reported as 0.</p>
<p class="small">At the default parameters: c_h = 170.178 N s/m, D = 144.963 N s/m,
tau1 = 0.26558 s, dps_min = 27804.29 Pa. A 6.9e4 Pa step of p_s from rest gives t63 = 0.2198 s and
v_ss = 0.18017 m/s (incompressible, ideal_viscous).</p>
"##;

fn variables_section(h: &mut String) {
    h.push_str("\n<h2 id=\"variables\">5. Variables</h2>\n");
    let _ = writeln!(h, "<p>{} variables. <code>start</code> is the default value; units are SI.</p>", VARIABLES.len());
    h.push_str(
        "<table>\n<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th>\
         <th>initial</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th>\
         <th>description</th></tr>\n",
    );
    for v in VARIABLES.iter() {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td class=\"num\">{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>\
             <td class=\"num\">{}</td><td>{}</td></tr>",
            esc(v.name),
            v.vr,
            causality(v.causality),
            variability(v.variability),
            v.initial.map(initial).unwrap_or(""),
            type_str(v.ty),
            esc(&unit_str(v)),
            esc(&value_str(v, v.start)),
            esc(&value_str(v, v.min)),
            esc(&value_str(v, v.max)),
            esc(v.description),
        );
    }
    h.push_str("</table>\n");

    if !ENUMERATIONS.is_empty() {
        h.push_str("<h3>Enumerations</h3>\n");
        for e in ENUMERATIONS.iter() {
            let _ = writeln!(
                h,
                "<table>\n<tr><th colspan=\"3\"><code>{}</code></th></tr>\n\
                 <tr><th>value</th><th>item</th><th>description</th></tr>",
                esc(e.name)
            );
            for (name, value, desc) in e.items.iter() {
                let _ = writeln!(
                    h,
                    "<tr><td class=\"num\">{}</td><td><code>{}</code></td><td>{}</td></tr>",
                    value,
                    esc(name),
                    esc(desc)
                );
            }
            h.push_str("</table>\n");
        }
    }

    if !UNITS.is_empty() {
        h.push_str(
            "<h3>Units</h3>\n<table>\n<tr><th>unit</th><th>SI base exponents</th>\
             <th>display units</th></tr>\n",
        );
        for u in UNITS.iter() {
            let mut base = Vec::new();
            for (sym, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
                match e {
                    0 => {}
                    1 => base.push(sym.to_string()),
                    _ => base.push(format!("{sym}^{e}")),
                }
            }
            let base = if base.is_empty() { "1".to_string() } else { base.join(" ") };
            let display: Vec<String> = u
                .display
                .iter()
                .map(|d| {
                    if d.offset == 0.0 {
                        format!("{} (&times; {})", esc(d.name), fmt_num(d.factor))
                    } else {
                        format!("{} (&times; {} + {})", esc(d.name), fmt_num(d.factor), fmt_num(d.offset))
                    }
                })
                .collect();
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td></tr>",
                esc(u.name),
                esc(&base),
                display.join(", ")
            );
        }
        h.push_str("</table>\n");
    }
}

/// The variable table as Markdown, for the README (between `README_BEGIN` and `README_END`).
pub fn variables_markdown() -> String {
    let mut m = String::new();
    m.push_str("| name | causality | variability | type | unit | start | description |\n");
    m.push_str("|---|---|---|---|---|---|---|\n");
    for v in VARIABLES.iter() {
        let ty = match v.ty {
            VarType::Enumeration(name) => format!("Enumeration {name}"),
            t => type_str(t),
        };
        let _ = writeln!(
            m,
            "| `{}` | {} | {} | {} | {} | {} | {} |",
            v.name,
            causality(v.causality),
            variability(v.variability),
            ty,
            unit_str(v),
            value_str(v, v.start),
            v.description.replace('|', "\\|"),
        );
    }
    m
}

/// Markers of the generated variable table in README.md.
pub const README_BEGIN: &str = "<!-- variables:begin (generated by `cargo xtask md` from src/variables.rs) -->";
pub const README_END: &str = "<!-- variables:end -->";

/// `readme` with the text between the markers replaced by [`variables_markdown`]; None if the
/// markers are missing.
pub fn readme_with_variables(readme: &str) -> Option<String> {
    let b = readme.find(README_BEGIN)? + README_BEGIN.len();
    let e = b + readme[b..].find(README_END)?;
    Some(format!("{}\n{}{}", &readme[..b], variables_markdown(), &readme[e..]))
}

fn type_str(t: VarType) -> String {
    match t {
        VarType::Real => "Real".into(),
        VarType::Integer => "Integer".into(),
        VarType::Boolean => "Boolean".into(),
        VarType::Enumeration(name) => format!("Enumeration ({})", esc(name)),
    }
}

fn unit_str(v: &Var) -> String {
    match (v.unit, v.display_unit) {
        (Some(u), Some(d)) if d != u => format!("{u} (display {d})"),
        (Some(u), _) => u.to_string(),
        _ => String::new(),
    }
}

/// A start/min/max value in the variable's type.
fn value_str(v: &Var, x: Option<f64>) -> String {
    let Some(x) = x else { return String::new() };
    match v.ty {
        VarType::Real => fmt_num(x),
        VarType::Integer => format!("{}", x as i64),
        VarType::Boolean => (if x != 0.0 { "true" } else { "false" }).to_string(),
        VarType::Enumeration(name) => {
            let item =
                ENUMERATIONS.iter().find(|e| e.name == name).and_then(|e| e.items.iter().find(|it| it.1 as f64 == x));
            match item {
                Some((item, value, _)) => format!("{value} ({item})"),
                None => format!("{}", x as i64),
            }
        }
    }
}

/// Shortest round-trip decimal, in exponent form for very large/small magnitudes.
fn fmt_num(x: f64) -> String {
    let a = x.abs();
    if x != 0.0 && x.is_finite() && !(1e-3..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// HTML-escapes text for element content and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn page_lists_every_variable_and_is_deterministic() {
        let a = documentation_html("HydraulicActuator", "{guid}");
        let b = documentation_html("HydraulicActuator", "{guid}");
        assert_eq!(a, b);
        assert!(a.starts_with("<!DOCTYPE html>"));
        assert!(a.trim_end().ends_with("</html>"));
        for v in VARIABLES.iter() {
            assert!(
                a.contains(&format!("<td><code>{}</code></td>", esc(v.name))),
                "variable {} missing from the page",
                v.name
            );
        }
        for section in ["id=\"friction\"", "id=\"stickslip\"", "id=\"mechanics\"", "id=\"linear\""] {
            assert!(a.contains(section), "{section} missing");
        }
    }

    #[test]
    fn numbers_and_escaping() {
        assert_eq!(fmt_num(1.442e8), "1.442e8");
        assert_eq!(fmt_num(38.5), "38.5");
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(4.854369e-10), "4.854369e-10");
        assert_eq!(esc("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
