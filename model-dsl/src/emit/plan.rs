//! The plan of the hot functions (`rhs`, `output`, `accelerations`): which rows of M are
//! coupled (solved with LDLᵀ) and the pattern of L, each row's terms grouped by equal
//! coefficient, and the coefficient fields of `Model` those groups multiply by.
//!
//! Row i of `M q̈ = E0 u − C q̇ − K q` (and of `M w = E1 u`) is a sum of `coef · var`.
//! Where row i of M is diagonal, M⁻¹ is folded in: `coef / m_ii`. Terms whose
//! coefficients are equal up to sign form one group `± scale · (±v₁ ± v₂ …)`, so that
//! `kwf/m1·q1 + kwf/m1·q2` costs one multiplication. A scale is 1 (no multiplication), a
//! literal, or a field `c{k}` of `Model`, computed once in `Model::new`.

use super::expr::normalize_sign;
use crate::derivation::Derivation;
use crate::expr::Expr;
use crate::matrices::ExprMatrix;
use proc_macro2::Ident;
use quote::format_ident;
use std::collections::BTreeMap;

/// A variable of the hot functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(super) enum Var {
    /// Coordinate q_i (= state x₁ᵢ).
    Q(usize),
    /// Physical rate q̇_i (with base motion, in `rhs` and `output`: v_i = q̇_i − (P u̇)_i).
    Qd(usize),
    /// State x₂ᵢ = q̇_i − (M⁻¹E1 u)_i.
    V(usize),
    /// Input u_k.
    U(usize),
    /// Input rate u̇_k.
    Ud(usize),
    /// Base motion: state x₁ᵢ = q_i − (P u)_i, P = M⁻¹E2 ([`super::base_motion`]).
    X1(usize),
    /// Base motion: (P u)_i.
    P(usize),
    /// Base motion: input acceleration ü_k.
    Udd(usize),
}

impl Var {
    /// The variable's name in the generated code.
    pub(super) fn ident(self, der: &Derivation) -> Ident {
        let m = &der.model;
        match self {
            Var::Q(i) => format_ident!("q_{}", m.coords[i].name),
            Var::Qd(i) => format_ident!("qd_{}", m.coords[i].name),
            Var::V(i) => format_ident!("v_{}", m.coords[i].name),
            Var::U(k) => format_ident!("u_{}", m.inputs[k].name),
            Var::Ud(k) => format_ident!("ud_{}", m.inputs[k].name),
            Var::X1(i) => format_ident!("xq_{}", m.coords[i].name),
            Var::P(i) => format_ident!("p_{}", m.coords[i].name),
            Var::Udd(k) => format_ident!("udd_{}", m.inputs[k].name),
        }
    }
}

/// A signed sum of variables, first sign positive, sorted.
pub(super) type Combo = Vec<(Var, bool)>;

/// What a group's combo is multiplied by.
#[derive(Clone, Debug)]
pub(super) enum Scale {
    One,
    Lit(f64),
    /// Coefficient field `c{k}` of `Model`.
    Field(usize),
}

/// `± scale * combo`.
#[derive(Clone, Debug)]
pub(super) struct Group {
    pub neg: bool,
    pub scale: Scale,
    pub combo: Combo,
}

/// A coefficient field: `shown` (expanded, factored) in its doc, `value` (the evaluation
/// form, [`ExprMatrix::numeric`]) computed in `Model::new`.
#[derive(Clone, Debug)]
pub(super) struct Field {
    pub shown: Expr,
    pub value: Expr,
}

/// What a coefficient slot `c{k}` of `Model` holds. The hot functions multiply by slots,
/// not by fields: a field is stored with the sign its use needs (`x − c·y` is `x + (−c)·y`,
/// the same bits), and the slots of two rows computed side by side sit next to each other
/// ([`Plan::slot_pair`]), so that the two rows are the same operations on adjacent
/// numbers, which a compiler computes as one two-lane vector (SSE2's `mulpd`, `addpd`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Slot {
    /// 0: the partner of a term that the other row of its pair does not have.
    Zero,
    /// A literal, by its bits.
    Lit(u64),
    /// Field `field`, negated when `neg`.
    Field { field: usize, neg: bool },
}

impl Slot {
    /// The slot of a group's scale with the group's sign folded in (`None` for a scale 1
    /// with a positive sign: no multiplication).
    pub(super) fn of(scale: &Scale, neg: bool) -> Option<Slot> {
        let sign: f64 = if neg { -1.0 } else { 1.0 };
        match *scale {
            Scale::One if !neg => None,
            Scale::One => Some(Slot::Lit(sign.to_bits())),
            Scale::Lit(x) => Some(Slot::Lit((sign * x).to_bits())),
            Scale::Field(field) => Some(Slot::Field { field, neg }),
        }
    }
}

/// A term of a row: `coef * var`, `coef` in normal form and in evaluation form.
pub(super) type Term = (Expr, Expr, Var);

pub(super) struct Plan<'a> {
    pub der: &'a Derivation,
    /// Number of coordinates.
    pub n: usize,
    /// Number of inputs.
    pub m: usize,
    /// Rows whose M row has off-diagonal entries: solved with LDLᵀ.
    pub coupled: Vec<bool>,
    /// Structural pattern of L (strictly lower), over coupled rows (an uncoupled row's
    /// is empty).
    pub lpat: Vec<Vec<bool>>,
    /// Coefficient fields of `Model`: expressions in the parameters.
    pub fields: Vec<Field>,
    field_index: BTreeMap<Expr, usize>,
    /// The coefficient slots of `Model`, in memory order.
    pub slots: Vec<Slot>,
    /// The first slot holding each value.
    slot_index: BTreeMap<Slot, usize>,
    /// The pairs allocated by [`Plan::slot_pair`].
    pair_index: BTreeMap<(Slot, Slot), usize>,
}

impl<'a> Plan<'a> {
    pub(super) fn new(der: &'a Derivation) -> Plan<'a> {
        let n = der.model.coords.len();
        let m = der.model.inputs.len();
        let mut coupled = vec![false; n];
        for (i, j, _) in der.lin.mass.nonzeros() {
            coupled[i] |= i != j;
            coupled[j] |= i != j;
        }
        // Rows of L only for the coupled rows: an uncoupled row is never read.
        let mut lpat: Vec<Vec<bool>> = coupled
            .iter()
            .map(|&c| if c { vec![false; n] } else { Vec::new() })
            .collect();
        for (i, j, _) in der.lin.mass.nonzeros() {
            if i != j {
                lpat[i.max(j)][i.min(j)] = true;
            }
        }
        // Symbolic fill-in of the elimination: the rows below k that column k reaches
        // are joined pairwise (the cost of the fill, not n³).
        let rows: Vec<usize> = (0..n).filter(|&i| coupled[i]).collect();
        for (at, &k) in rows.iter().enumerate() {
            let below: Vec<usize> = rows[at + 1..]
                .iter()
                .copied()
                .filter(|&i| lpat[i][k])
                .collect();
            for (b, &i) in below.iter().enumerate() {
                for &j in &below[..b] {
                    lpat[i][j] = true;
                }
            }
        }
        Plan {
            der,
            n,
            m,
            coupled,
            lpat,
            fields: Vec::new(),
            field_index: BTreeMap::new(),
            slots: Vec::new(),
            slot_index: BTreeMap::new(),
            pair_index: BTreeMap::new(),
        }
    }

    fn push_slot(&mut self, s: Slot) -> usize {
        self.slots.push(s);
        let k = self.slots.len() - 1;
        self.slot_index.entry(s).or_insert(k);
        k
    }

    /// Two adjacent slots holding `a` and `b`, the first at an even index (16-byte aligned
    /// in f64: `Model` is `align(16)`); the same pair again is the same slots.
    pub(super) fn slot_pair(&mut self, a: Slot, b: Slot) -> usize {
        if let Some(&k) = self.pair_index.get(&(a, b)) {
            return k;
        }
        if self.slots.len() % 2 == 1 {
            self.push_slot(Slot::Zero);
        }
        let k = self.push_slot(a);
        self.push_slot(b);
        self.pair_index.insert((a, b), k);
        k
    }

    /// A slot for field `field`, signed by `neg`, for a row computed alone: a slot holding
    /// the value or its negation where one exists (then the returned sign is flipped: the
    /// term is subtracted), else a new one.
    pub(super) fn slot(&mut self, field: usize, neg: bool) -> (usize, bool) {
        let want = Slot::Field { field, neg };
        let other = Slot::Field { field, neg: !neg };
        if let Some(&k) = self.slot_index.get(&want) {
            return (k, false);
        }
        if let Some(&k) = self.slot_index.get(&other) {
            return (k, true);
        }
        (self.push_slot(want), false)
    }

    /// The coupled rows, in order.
    pub(super) fn coupled_rows(&self) -> Vec<usize> {
        (0..self.n).filter(|&i| self.coupled[i]).collect()
    }

    fn field(&mut self, key: Expr, value: Expr) -> usize {
        if let Some(&i) = self.field_index.get(&key) {
            return i;
        }
        self.fields.push(Field {
            shown: key.factor(),
            value,
        });
        self.field_index.insert(key, self.fields.len() - 1);
        self.fields.len() - 1
    }

    /// Groups the terms `coef * var` of row `i`, folding M⁻¹ for uncoupled rows.
    pub(super) fn row(&mut self, i: usize, terms: Vec<Term>) -> Vec<Group> {
        let mass = &self.der.lin.mass;
        let scale_by = if self.coupled[i] {
            None
        } else {
            let inv = |e: Expr| Expr::pow(e, Expr::int(-1));
            Some((inv(mass.get(i, i)), inv(mass.numeric(i, i))))
        };
        // key (normal form, sign normalized) → the evaluation form of `+key`.
        let mut keys: Vec<(Expr, Expr)> = Vec::new();
        let mut members: BTreeMap<Expr, Combo> = BTreeMap::new();
        for (coef, value, var) in terms {
            let (coef, value) = match &scale_by {
                Some((s, sv)) => (Expr::mul([coef, s.clone()]), Expr::mul([value, sv.clone()])),
                None => (coef, value),
            };
            if coef.is_zero() {
                continue;
            }
            let (neg, abs) = normalize_sign(&coef);
            if !members.contains_key(&abs) {
                keys.push((abs.clone(), if neg { value.neg() } else { value }));
            }
            members.entry(abs).or_default().push((var, neg));
        }
        let mut groups = Vec::new();
        for (key, value) in keys {
            let mut combo = members.remove(&key).unwrap_or_default();
            combo.sort();
            let neg = combo[0].1;
            if neg {
                for c in &mut combo {
                    c.1 = !c.1;
                }
            }
            let scale = match key.as_num() {
                Some(x) if x.is_one() => Scale::One,
                Some(x) => Scale::Lit(x.to_f64()),
                None => Scale::Field(self.field(key, value)),
            };
            groups.push(Group { neg, scale, combo });
        }
        groups
    }

    pub(super) fn entries(
        mat: &ExprMatrix,
        i: usize,
        var: impl Fn(usize) -> Var,
        sign: bool,
    ) -> Vec<Term> {
        let signed = |e: Expr| if sign { e.neg() } else { e };
        mat.row(i)
            .map(|(j, e)| (signed(e.clone()), signed(mat.numeric(i, j)), var(j)))
            .collect()
    }

    /// Rows of `M w = E1 u`.
    pub(super) fn w_rows(&mut self) -> Vec<Vec<Group>> {
        (0..self.n)
            .map(|i| {
                let t = Self::entries(&self.der.lin.input_damping, i, Var::U, false);
                self.row(i, t)
            })
            .collect()
    }

    /// Rows of `M q̈ = E0 u [+ E1 u̇] − C q̇ − K q`.
    pub(super) fn acc_rows(&mut self, with_ud: bool) -> Vec<Vec<Group>> {
        (0..self.n)
            .map(|i| {
                let lin = &self.der.lin;
                let mut t = Self::entries(&lin.input_stiffness, i, Var::U, false);
                if with_ud {
                    t.extend(Self::entries(&lin.input_damping, i, Var::Ud, false));
                }
                t.extend(Self::entries(&lin.damping, i, Var::Qd, true));
                t.extend(Self::entries(&lin.stiffness, i, Var::Q, true));
                self.row(i, t)
            })
            .collect()
    }
}
