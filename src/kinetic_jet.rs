//! `KineticJet`: one forward pass of `T(t, q, q̇)` that yields every term of Lagrange's
//! equations that comes from `T`.
//!
//! The generic path needs, from the kinetic energy, the mass matrix `M = ∂²T/∂q̇²`, the
//! convective terms `(∂²T/∂q̇∂q)q̇ + ∂²T/∂q̇∂t` and `∂T/∂q`. With num-dual's types that is three
//! passes over `T` (a `Dual2SVec` over `q̇`, a `DualSVec<Dual64>` over `q̇` and along the motion,
//! a `DualSVec` over `q`), each evaluating every sine and cosine of `T` again, and the first
//! carries an N × N Hessian through every operation, including the many operations of a `T`
//! typed by hand that act on functions of `q` alone. This number carries, for a value
//! `x(t, q, q̇)` at the state,
//!
//! | part | meaning |
//! |---|---|
//! | `re` | `x` |
//! | `dq` | `∂x/∂q` (N) |
//! | `ds` | `d/ds x(t + s, q + q̇ s, q̇)` at `s = 0`: `∂x/∂q · q̇ + ∂x/∂t` |
//! | `g`  | `∂x/∂q̇` (N) |
//! | `gs` | `d/ds ∂x/∂q̇` along the same motion at fixed `q̇` (N) |
//! | `h`  | `∂²x/∂q̇²`, its upper triangle (`i ≤ j`) only; the lower one stays zero |
//!
//! and an *order* that says which parts can be non-zero, exactly, from how the value was built
//! (not from its numbers): a constant (`D::from(2.0)`, a mass) has none; a function of `(t, q)`
//! alone has `dq` and `ds`; a value whose `∂²/∂q̇²` is identically zero by construction (a
//! velocity typed by hand, `q̇₃ · cos q₄ · l`) has `g` and `gs` too; only a product of two such
//! values, or a nonlinear function of one, carries `h`. So a kinetic energy typed as
//! `½ Σ m v²` forms outer products `g gᵀ` only where two velocities are multiplied, and every
//! operation on functions of `q` costs a first-order dual's work. The order is a statement about
//! the arithmetic that built the value, so nothing is assumed about `T`: a `T` that is not
//! quadratic in `q̇` (a relativistic particle, `q̇³` terms) takes the full product and chain rules
//! wherever it needs them and stays exact.
//!
//! Every operation, comparison, conversion and elementary function comes from num-dual's own
//! macros (`impl_dual!`, `impl_second_derivatives!`) in terms of [`KineticJet::chain_rule`] and
//! the product rule below, as for num-dual's `Dual2Vec` and the crate's `MotionJet`; the tests
//! below compare every operation and elementary function with num-dual's `Dual2SVec64` (for
//! `g`, `h`), `DualSVec64` (for `dq`) and `DualSVec<Dual64>` (for `ds`, `gs`), and
//! `tests/generic_route.rs` compares the equations of motion with those of num-dual's passes.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, Scalar, U1};
use num_dual::{
    chain_rule, first, impl_comparisons, impl_derivatives, impl_dual_struct, impl_float_const,
    impl_from_f, impl_from_primitive, impl_inv, impl_iterator, impl_neg, impl_num,
    impl_second_derivatives, impl_signed, impl_zero_one, second, third, zeroth, DualNum,
    DualNumFloat, DualStruct,
};
use num_traits::{FloatConst, FromPrimitive, Inv, Num, One, Signed, Zero};
use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

/// No derivative part: a constant.
pub(crate) const CONSTANT: u8 = 0;
/// `dq`, `ds` only: a function of `(t, q)`.
pub(crate) const CONFIGURATION: u8 = 1;
/// `dq`, `ds`, `g`, `gs`: `∂²/∂q̇²` is zero by construction.
pub(crate) const AFFINE: u8 = 2;
/// Every part.
pub(crate) const FULL: u8 = 3;

/// `∂x/∂q̇` and its derivative along the motion.
#[derive(Clone, Debug)]
pub(crate) struct Velocity<T: Scalar, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// `∂/∂q̇`.
    pub g: OVector<T, D>,
    /// `d/ds ∂/∂q̇`.
    pub gs: OVector<T, D>,
}

impl<T: Scalar + Copy, const N: usize> Copy for Velocity<T, nalgebra::Const<N>> {}

/// The derivative parts of a [`KineticJet`]. The parts a value cannot have are `None` (and the
/// gradient of a constant zero), so that an operation on functions of `q` alone never touches
/// the velocity parts or the Hessian, not even to write zeros.
#[derive(Clone, Debug)]
pub(crate) struct Parts<T: Scalar, D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// No derivative at all (then `dq` and `ds` are zero and the options `None`).
    pub constant: bool,
    /// `∂/∂q`.
    pub dq: OVector<T, D>,
    /// `d/ds` along `(1, q̇)` in `(t, q)`.
    pub ds: T,
    /// `∂/∂q̇` and `d/ds ∂/∂q̇`, if the value depends on q̇.
    pub vel: Option<Velocity<T, D>>,
    /// `∂²/∂q̇²`, upper triangle (the lower one zero), if not zero by construction.
    pub h: Option<OMatrix<T, D, D>>,
}

impl<T: Scalar + Copy, const N: usize> Copy for Parts<T, nalgebra::Const<N>> {}

/// The dimension's compile-time length (only `Const<N>` occurs in this crate; a `Dyn` dimension
/// would give empty parts).
#[inline(always)]
fn dim<D: Dim>() -> D {
    D::from_usize(D::try_to_usize().unwrap_or(0))
}

/// `y += a · x`, without nalgebra's `axpy`, which multiplies `y` by its `β = 1` too.
#[inline(always)]
fn add_scaled<T: DualNum, D: Dim>(y: &mut OVector<T, D>, a: T, x: &OVector<T, D>)
where
    DefaultAllocator: Allocator<D>,
{
    y.zip_apply(x, |yi, xi| *yi += xi * a.clone());
}

/// `h += c · (a bᵀ + b aᵀ)` on the upper triangle, `c = 1` if `None` (`a = b` gives
/// `2c · a aᵀ`).
#[inline(always)]
fn add_symmetric_product<T: DualNum, D: Dim>(
    h: &mut OMatrix<T, D, D>,
    a: &OVector<T, D>,
    b: &OVector<T, D>,
    c: Option<&T>,
) where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    let n = a.len();
    for j in 0..n {
        for i in 0..=j {
            let v = a[i].clone() * b[j].clone() + b[i].clone() * a[j].clone();
            h[(i, j)] += match c {
                Some(c) => v * c.clone(),
                None => v,
            };
        }
    }
}

/// `h · f`.
#[inline(always)]
fn upper_scaled<T: DualNum, D: Dim>(h: &OMatrix<T, D, D>, f: &T) -> OMatrix<T, D, D>
where
    DefaultAllocator: Allocator<D, D>,
{
    // The whole matrix (its lower triangle is zero): a loop over N² contiguous entries
    // vectorises, one over the triangle does not, and measured slower.
    h * f.clone()
}

impl<T: DualNum, D: Dim> Parts<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// Every part zero.
    #[inline(always)]
    fn zero() -> Self {
        Self {
            constant: true,
            dq: OVector::zeros_generic(dim::<D>(), U1),
            ds: T::zero(),
            vel: None,
            h: None,
        }
    }

    /// [`CONSTANT`], [`CONFIGURATION`], [`AFFINE`] or [`FULL`].
    pub fn order(&self) -> u8 {
        if self.h.is_some() {
            FULL
        } else if self.vel.is_some() {
            AFFINE
        } else if self.constant {
            CONSTANT
        } else {
            CONFIGURATION
        }
    }

    /// `∂/∂q̇` (zero if the value does not depend on q̇).
    pub fn g(&self) -> OVector<T, D> {
        self.vel
            .as_ref()
            .map_or_else(|| OVector::zeros_generic(dim::<D>(), U1), |v| v.g.clone())
    }

    /// `d/ds ∂/∂q̇`.
    pub fn gs(&self) -> OVector<T, D> {
        self.vel
            .as_ref()
            .map_or_else(|| OVector::zeros_generic(dim::<D>(), U1), |v| v.gs.clone())
    }

    /// Every part times `f`.
    #[inline(always)]
    fn scaled(&self, f: &T) -> Self {
        if self.constant {
            return Self::zero();
        }
        Self {
            constant: false,
            dq: &self.dq * f.clone(),
            ds: self.ds.clone() * f.clone(),
            vel: self.vel.as_ref().map(|v| Velocity {
                g: &v.g * f.clone(),
                gs: &v.gs * f.clone(),
            }),
            h: self.h.as_ref().map(|h| upper_scaled(h, f)),
        }
    }

    /// `self + other` (or `self − other`) part by part, over the parts `other` has.
    #[inline(always)]
    fn accumulate(&mut self, other: &Self, subtract: bool) {
        if other.constant {
            return;
        }
        self.constant = false;
        if subtract {
            self.dq -= &other.dq;
            self.ds -= other.ds.clone();
        } else {
            self.dq += &other.dq;
            self.ds += other.ds.clone();
        }
        match (&mut self.vel, &other.vel) {
            (_, None) => {}
            (Some(v), Some(w)) => {
                if subtract {
                    v.g -= &w.g;
                    v.gs -= &w.gs;
                } else {
                    v.g += &w.g;
                    v.gs += &w.gs;
                }
            }
            (v @ None, Some(w)) => {
                *v = Some(if subtract {
                    Velocity {
                        g: -w.g.clone(),
                        gs: -w.gs.clone(),
                    }
                } else {
                    w.clone()
                })
            }
        }
        match (&mut self.h, &other.h) {
            (_, None) => {}
            (Some(h), Some(k)) => {
                if subtract {
                    *h -= k;
                } else {
                    *h += k;
                }
            }
            (h @ None, Some(k)) => {
                *h = Some(if subtract {
                    upper_scaled(k, &-T::one())
                } else {
                    k.clone()
                })
            }
        }
    }
}

impl<T: DualNum, D: Dim> Neg for Parts<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        if self.constant {
            return self;
        }
        Self {
            constant: false,
            dq: -self.dq,
            ds: -self.ds,
            vel: self.vel.map(|v| Velocity { g: -v.g, gs: -v.gs }),
            h: self.h.map(|h| upper_scaled(&h, &-T::one())),
        }
    }
}

impl<T: DualNum, D: Dim> MulAssign<T> for Parts<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    #[inline(always)]
    fn mul_assign(&mut self, f: T) {
        if self.constant {
            return;
        }
        self.dq *= f.clone();
        self.ds *= f.clone();
        if let Some(v) = &mut self.vel {
            v.g *= f.clone();
            v.gs *= f.clone();
        }
        if let Some(h) = &mut self.h {
            *h *= f;
        }
    }
}

impl<T: DualNum, D: Dim> DivAssign<T> for Parts<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    #[inline(always)]
    fn div_assign(&mut self, f: T) {
        // Divided part by part, as num-dual does, rather than multiplied by a rounded 1/x.
        if self.constant {
            return;
        }
        self.dq /= f.clone();
        self.ds /= f.clone();
        if let Some(v) = &mut self.vel {
            v.g /= f.clone();
            v.gs /= f.clone();
        }
        if let Some(h) = &mut self.h {
            *h /= f;
        }
    }
}

impl<T: DualNum, D: Dim> Mul<&T> for Parts<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = Self;
    #[inline(always)]
    fn mul(mut self, factor: &T) -> Self {
        self *= factor.clone();
        self
    }
}

/// A number carrying `∂/∂q`, `d/ds`, `∂/∂q̇`, `d/ds ∂/∂q̇` and `∂²/∂q̇²` with an exact record of
/// which of them can be non-zero. See the [module documentation](self).
#[derive(Clone, Debug)]
pub(crate) struct KineticJet<T: Scalar, D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// Value.
    pub re: T,
    /// The derivatives.
    pub parts: Parts<T, D>,
}

impl<T: Scalar + Copy, const N: usize> Copy for KineticJet<T, nalgebra::Const<N>> {}

impl<T: DualNum, D: Dim> KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// From its parts.
    #[inline(always)]
    pub fn new(re: T, parts: Parts<T, D>) -> Self {
        Self { re, parts }
    }

    /// A constant.
    #[inline(always)]
    pub fn from_re(re: T) -> Self {
        Self::new(re, Parts::zero())
    }

    /// Time `t`, moving at unit rate along the motion.
    #[inline]
    pub fn time(t: T) -> Self {
        let mut x = Self::from_re(t);
        x.parts.ds = T::one();
        x.parts.constant = false;
        x
    }

    /// `f(x)` from `f(re)`, `f′(re)`, `f″(re)`. A constant stays a constant even where `f′` or
    /// `f″` is infinite (`sqrt` at 0, `acos` at 1), as with num-dual's empty derivatives.
    #[inline(always)]
    fn chain_rule(&self, f0: T, f1: T, f2: T) -> Self {
        let a = &self.parts;
        if a.constant {
            return Self::from_re(f0);
        }
        let (vel, h) = match &a.vel {
            None => (None, None),
            Some(v) => {
                let mut gs = &v.gs * f1.clone();
                add_scaled(&mut gs, a.ds.clone() * f2.clone(), &v.g);
                let mut h = match &a.h {
                    Some(h) => upper_scaled(h, &f1),
                    None => OMatrix::zeros_generic(dim::<D>(), dim::<D>()),
                };
                // f″ g gᵀ = ½ f″ (g gᵀ + g gᵀ).
                let half = T::from(T::Primitive::HALF);
                add_symmetric_product(&mut h, &v.g, &v.g, Some(&(f2 * half)));
                (
                    Some(Velocity {
                        g: &v.g * f1.clone(),
                        gs,
                    }),
                    Some(h),
                )
            }
        };
        Self::new(
            f0,
            Parts {
                constant: false,
                dq: &a.dq * f1.clone(),
                ds: a.ds.clone() * f1,
                vel,
                h,
            },
        )
    }
}

impl<T: DualNum, const N: usize> KineticJet<T, nalgebra::Const<N>> {
    /// The coordinate `qᵢ = re` moving at `rate = q̇ᵢ`: `dq = eᵢ`, `ds = rate`.
    #[inline]
    pub fn coordinate(re: T, index: usize, rate: T) -> Self {
        let mut x = Self::from_re(re);
        x.parts.dq[index] = T::one();
        x.parts.ds = rate;
        x.parts.constant = false;
        x
    }

    /// The velocity `q̇ᵢ = re`: `g = eᵢ`.
    #[inline]
    pub fn velocity(re: T, index: usize) -> Self {
        let mut x = Self::from_re(re);
        let mut g = nalgebra::SVector::<T, N>::zeros();
        g[index] = T::one();
        x.parts.vel = Some(Velocity {
            g,
            gs: nalgebra::SVector::zeros(),
        });
        x.parts.constant = false;
        x
    }

    /// `∂²x/∂q̇²` as a full symmetric matrix.
    pub fn hessian(&self) -> nalgebra::SMatrix<T, N, N> {
        match &self.parts.h {
            Some(h) => nalgebra::SMatrix::from_fn(|i, j| h[(i.min(j), i.max(j))].clone()),
            None => nalgebra::SMatrix::zeros(),
        }
    }
}

/* product rule */
impl<T: DualNum, D: Dim> Mul<&KineticJet<T, D>> for &KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = KineticJet<T, D>;
    #[inline(always)]
    fn mul(self, other: &KineticJet<T, D>) -> KineticJet<T, D> {
        let (a, b) = (&self.parts, &other.parts);
        let (ar, br) = (&self.re, &other.re);
        let re = ar.clone() * br.clone();
        // A constant factor scales the other one.
        if a.constant {
            return KineticJet::new(re, b.scaled(ar));
        }
        if b.constant {
            return KineticJet::new(re, a.scaled(br));
        }
        let mut dq = &a.dq * br.clone();
        add_scaled(&mut dq, ar.clone(), &b.dq);
        let ds = a.ds.clone() * br.clone() + b.ds.clone() * ar.clone();
        let vel = match (&a.vel, &b.vel) {
            (None, None) => None,
            (Some(v), None) => {
                let mut gs = &v.gs * br.clone();
                add_scaled(&mut gs, b.ds.clone(), &v.g);
                Some(Velocity {
                    g: &v.g * br.clone(),
                    gs,
                })
            }
            (None, Some(w)) => {
                let mut gs = &w.gs * ar.clone();
                add_scaled(&mut gs, a.ds.clone(), &w.g);
                Some(Velocity {
                    g: &w.g * ar.clone(),
                    gs,
                })
            }
            (Some(v), Some(w)) => {
                let mut g = &v.g * br.clone();
                add_scaled(&mut g, ar.clone(), &w.g);
                let mut gs = &v.gs * br.clone();
                add_scaled(&mut gs, b.ds.clone(), &v.g);
                add_scaled(&mut gs, ar.clone(), &w.gs);
                add_scaled(&mut gs, a.ds.clone(), &w.g);
                Some(Velocity { g, gs })
            }
        };
        let mut h = match (&a.h, &b.h) {
            (None, None) => None,
            (Some(h), None) => Some(upper_scaled(h, br)),
            (None, Some(k)) => Some(upper_scaled(k, ar)),
            (Some(h), Some(k)) => {
                let mut out = h * br.clone();
                out.zip_apply(k, |x, y| *x += y * ar.clone());
                Some(out)
            }
        };
        if let (Some(v), Some(w)) = (&a.vel, &b.vel) {
            let h = h.get_or_insert_with(|| OMatrix::zeros_generic(dim::<D>(), dim::<D>()));
            add_symmetric_product(h, &v.g, &w.g, None);
        }
        KineticJet::new(
            re,
            Parts {
                constant: false,
                dq,
                ds,
                vel,
                h,
            },
        )
    }
}

/* quotient rule, as a product with the reciprocal */
impl<T: DualNum, D: Dim> Div<&KineticJet<T, D>> for &KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = KineticJet<T, D>;
    #[inline(always)]
    fn div(self, other: &KineticJet<T, D>) -> KineticJet<T, D> {
        if other.parts.constant {
            // A division by a constant divides every part (no rounded reciprocal).
            let mut p = self.parts.clone();
            p /= other.re.clone();
            return KineticJet::new(self.re.clone() / other.re.clone(), p);
        }
        let mut q = self * &other.recip();
        // The value as the plain division rounds it.
        q.re = self.re.clone() / other.re.clone();
        q
    }
}

impl<T: DualNum, D: Dim> fmt::Display for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let p = &self.parts;
        write!(
            f,
            "{} (order {}; ∂q {:?}; d/ds {}; ∂q̇ {:?}; d/ds ∂q̇ {:?}; ∂²q̇ {:?})",
            self.re,
            p.order(),
            p.dq.as_slice(),
            p.ds,
            p.g().as_slice(),
            p.gs().as_slice(),
            p.h.as_ref().map(|h| h.as_slice())
        )
    }
}

/// The arithmetic operators in every by-value/by-reference combination, and the scalar
/// operators, as num-dual's `impl_add_sub_rem!`, `forward_binop!` and `impl_scalar_op!` write
/// them but `#[inline(always)]`: a jet is a few hundred bytes, and a call that is not inlined
/// copies its arguments and its result (measured: a third of the pass in `memcpy`).
macro_rules! kinetic_jet_ops {
    ($($trt:ident, $mth:ident, $op:tt);*) => {$(
        impl<T: DualNum, D: Dim> $trt<KineticJet<T, D>> for &KineticJet<T, D>
        where
            DefaultAllocator: Allocator<D> + Allocator<D, D>,
        {
            type Output = KineticJet<T, D>;
            #[inline(always)]
            fn $mth(self, rhs: KineticJet<T, D>) -> KineticJet<T, D> {
                self $op &rhs
            }
        }

        impl<T: DualNum, D: Dim> $trt<&KineticJet<T, D>> for KineticJet<T, D>
        where
            DefaultAllocator: Allocator<D> + Allocator<D, D>,
        {
            type Output = KineticJet<T, D>;
            #[inline(always)]
            fn $mth(self, rhs: &KineticJet<T, D>) -> KineticJet<T, D> {
                &self $op rhs
            }
        }

        impl<T: DualNum, D: Dim> $trt for KineticJet<T, D>
        where
            DefaultAllocator: Allocator<D> + Allocator<D, D>,
        {
            type Output = KineticJet<T, D>;
            #[inline(always)]
            fn $mth(self, rhs: KineticJet<T, D>) -> KineticJet<T, D> {
                &self $op &rhs
            }
        }
    )*};
}

kinetic_jet_ops!(Add, add, +; Sub, sub, -; Mul, mul, *; Div, div, /);

impl<T: DualNum, D: Dim> Add<&KineticJet<T, D>> for &KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = KineticJet<T, D>;
    #[inline(always)]
    fn add(self, other: &KineticJet<T, D>) -> KineticJet<T, D> {
        // A copy and an in-place sum: measured cheaper than building the sum part by part.
        let mut parts = self.parts.clone();
        parts.accumulate(&other.parts, false);
        KineticJet::new(self.re.clone() + &other.re, parts)
    }
}

impl<T: DualNum, D: Dim> Sub<&KineticJet<T, D>> for &KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = KineticJet<T, D>;
    #[inline(always)]
    fn sub(self, other: &KineticJet<T, D>) -> KineticJet<T, D> {
        let mut parts = self.parts.clone();
        parts.accumulate(&other.parts, true);
        KineticJet::new(self.re.clone() - &other.re, parts)
    }
}

/// `%` is not implemented, as in num-dual (energies have no use for it).
impl<T: DualNum, D: Dim> Rem<&KineticJet<T, D>> for &KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = KineticJet<T, D>;
    fn rem(self, _other: &KineticJet<T, D>) -> KineticJet<T, D> {
        unimplemented!()
    }
}

/// The scalar operators (`x * 0.5`, `x + 2.0`, …), in place.
macro_rules! kinetic_jet_scalar_ops {
    ($($trt:ident, $mth:ident, $atrt:ident, $amth:ident, |$s:ident, $f:ident| $body:block);*) => {$(
        impl<T: DualNum<Primitive = F>, F: DualNumFloat, D: Dim> $atrt<F> for KineticJet<T, D>
        where
            DefaultAllocator: Allocator<D> + Allocator<D, D>,
        {
            #[inline(always)]
            fn $amth(&mut self, other: F) {
                let ($s, $f) = (self, other);
                $body
            }
        }

        impl<T: DualNum<Primitive = F>, F: DualNumFloat, D: Dim> $trt<F> for KineticJet<T, D>
        where
            DefaultAllocator: Allocator<D> + Allocator<D, D>,
        {
            type Output = Self;
            #[inline(always)]
            fn $mth(mut self, other: F) -> Self {
                self.$amth(other);
                self
            }
        }
    )*};
}

kinetic_jet_scalar_ops!(
    Mul, mul, MulAssign, mul_assign, |s, f| {
        s.re *= f;
        s.parts *= T::from(f);
    };
    Div, div, DivAssign, div_assign, |s, f| {
        s.re /= f;
        s.parts /= T::from(f);
    };
    Add, add, AddAssign, add_assign, |s, f| {
        s.re += f;
    };
    Sub, sub, SubAssign, sub_assign, |s, f| {
        s.re -= f;
    };
    Rem, rem, RemAssign, rem_assign, |_s, _f| {
        unimplemented!()
    }
);

impl<T: DualNum, D: Dim> AddAssign for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    #[inline(always)]
    fn add_assign(&mut self, other: Self) {
        self.re += other.re;
        self.parts.accumulate(&other.parts, false);
    }
}

impl<T: DualNum, D: Dim> SubAssign for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    #[inline(always)]
    fn sub_assign(&mut self, other: Self) {
        self.re -= other.re;
        self.parts.accumulate(&other.parts, true);
    }
}

impl<T: DualNum, D: Dim> MulAssign for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    #[inline(always)]
    fn mul_assign(&mut self, other: Self) {
        *self = &*self * &other;
    }
}

impl<T: DualNum, D: Dim> DivAssign for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    #[inline(always)]
    fn div_assign(&mut self, other: Self) {
        *self = &*self / &other;
    }
}

impl<T: DualNum, D: Dim> RemAssign for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    fn rem_assign(&mut self, _other: Self) {
        unimplemented!()
    }
}

impl<T: DualNum, D: Dim> Rem for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = Self;
    fn rem(self, _other: Self) -> Self {
        unimplemented!()
    }
}

impl<T: DualNum, D: Dim> Rem<&KineticJet<T, D>> for KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = Self;
    fn rem(self, _other: &Self) -> Self {
        unimplemented!()
    }
}

impl<T: DualNum, D: Dim> Rem<KineticJet<T, D>> for &KineticJet<T, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    type Output = KineticJet<T, D>;
    fn rem(self, _other: KineticJet<T, D>) -> KineticJet<T, D> {
        unimplemented!()
    }
}

// The rest of num-dual's `impl_dual!`, and its elementary functions through `chain_rule`.
impl_second_derivatives!(KineticJet, [parts], [D], [D], [D, D]);
impl_from_f!(KineticJet, [parts], [D], [D], [D, D]);
impl_zero_one!(KineticJet, [D], [D], [D, D]);
impl_neg!(KineticJet, [parts], [D], [D], [D, D]);
impl_inv!(KineticJet, [D], [D], [D, D]);
impl_iterator!(KineticJet, [D], [D], [D, D]);
impl_from_primitive!(KineticJet, [D], [D], [D, D]);
impl_signed!(KineticJet, [D], [D], [D, D]);
impl_num!(KineticJet, [D], [D], [D, D]);
impl_float_const!(KineticJet, [D], [D], [D, D]);
impl_dual_struct!(KineticJet, [D], [D], [D, D]);
impl_comparisons!(KineticJet, [D], [D], [D, D]);

#[cfg(test)]
mod tests {
    use super::{KineticJet, AFFINE, CONFIGURATION, CONSTANT, FULL};
    use nalgebra::{Const, SMatrix, SVector, U1};
    use num_dual::{Dual, Dual2SVec64, Dual64, DualNum, DualSVec64, DualVec};

    type Jet = KineticJet<f64, Const<2>>;
    type Dir = DualVec<Dual64, Const<2>>;

    /// The largest relative difference between the jet's parts and the same function evaluated
    /// with num-dual: `Dual2SVec64` over q̇ (`g`, `h`), `DualSVec64` over q (`dq`) and
    /// `DualVec<Dual64>` over q̇ with the inner dual along `(1, q̇)` (`ds`, `gs`).
    fn mismatch(jet: &Jet, hess: &Dual2SVec64<2>, grad: &DualSVec64<2>, dir: &Dir) -> f64 {
        let g: SVector<f64, 2> = hess.v1.unwrap_generic(U1, Const::<2>).transpose();
        let h: SMatrix<f64, 2, 2> = hess.v2.unwrap_generic(Const::<2>, Const::<2>);
        let dq: SVector<f64, 2> = grad.eps.unwrap_generic(Const::<2>, U1);
        let pd = dir.eps.unwrap_generic(Const::<2>, U1);
        let gs = pd.map(|d| d.eps);
        let ds = dir.re.eps;
        // num-dual's Hessian is symmetric up to rounding; the jet's is symmetric by construction.
        let h = (h + h.transpose()) * 0.5;
        let scale = 1.0 + hess.re.abs() + g.norm() + h.norm() + dq.norm() + ds.abs() + gs.norm();
        [
            (jet.re - hess.re).abs(),
            (jet.parts.g() - g).norm(),
            (jet.hessian() - h).norm(),
            (jet.parts.dq - dq).norm(),
            (jet.parts.ds - ds).abs(),
            (jet.parts.gs() - gs).norm(),
        ]
        .iter()
        .fold(0.0_f64, |m, e| m.max(*e))
            / scale
    }

    /// Every kind of operation and elementary function a model may use, one group per line, in
    /// the four number types, with arguments of every order: time, coordinates, velocities and
    /// products that are of full order before the function is applied.
    macro_rules! agree {
        ($name:expr, |$t:ident, $q:ident, $v:ident| $body:expr) => {{
            fn f<D: DualNum<Primitive = f64> + Copy>($t: D, $q: [D; 2], $v: [D; 2]) -> D {
                #[allow(unused_imports)]
                use num_traits::{FromPrimitive, Inv, One, Zero};
                $body
            }
            for &(t, q, qd) in &[
                (0.2, [0.3, 0.7], [1.1, -0.4]),
                (-0.7, [-0.45, 0.2], [-0.5, 2.0]),
                (1.3, [0.05, -0.9], [3.0, 0.1]),
            ] {
                let jet = f(
                    Jet::time(t),
                    [
                        Jet::coordinate(q[0], 0, qd[0]),
                        Jet::coordinate(q[1], 1, qd[1]),
                    ],
                    [Jet::velocity(qd[0], 0), Jet::velocity(qd[1], 1)],
                );
                let hess = f(
                    Dual2SVec64::<2>::from_re(t),
                    [Dual2SVec64::from_re(q[0]), Dual2SVec64::from_re(q[1])],
                    [
                        Dual2SVec64::from_re(qd[0]).derivative(0),
                        Dual2SVec64::from_re(qd[1]).derivative(1),
                    ],
                );
                let grad = f(
                    DualSVec64::<2>::from_re(t),
                    [
                        DualSVec64::from_re(q[0]).derivative(0),
                        DualSVec64::from_re(q[1]).derivative(1),
                    ],
                    [DualSVec64::from_re(qd[0]), DualSVec64::from_re(qd[1])],
                );
                let dir = f(
                    Dir::from_re(Dual::new(t, 1.0)),
                    [
                        Dir::from_re(Dual::new(q[0], qd[0])),
                        Dir::from_re(Dual::new(q[1], qd[1])),
                    ],
                    [
                        Dir::from_re(Dual::new(qd[0], 0.0)).derivative(0),
                        Dir::from_re(Dual::new(qd[1], 0.0)).derivative(1),
                    ],
                );
                let e = mismatch(&jet, &hess, &grad, &dir);
                assert!(
                    e < 1e-13,
                    "{}: relative mismatch {e:e} at {:?}: {jet}",
                    $name,
                    (t, q, qd)
                );
            }
        }};
    }

    #[test]
    fn agrees_with_num_dual_on_every_operation() {
        agree!("a kinetic energy typed by hand", |t, q, v| {
            let (s, c) = q[0].sin_cos();
            let x = v[0] * c * 0.7 - v[1] * q[1].sin() * t;
            let y = v[0] * s + v[1] * q[1].cos() * 1.5;
            (x * x + y * y) * 0.5 + v[1] * v[1] * (q[0] * q[1] + 2.0)
        });
        agree!(
            "products and sin_cos, sqrt, exp, atan2, powi, ln, cosh, tanh, powf",
            |t, q, v| {
                let (x, y) = (q[0] + v[0] * v[1], q[1] * v[1] - t);
                let (s, c) = (x * y).sin_cos();
                (s * x + c / (y * y + 1.5)).sqrt() * (x - y).exp() + (y * 3.0).atan2(x + 2.0)
                    - x.powi(3) * 0.25
                    + (y * y + 2.0).ln() / x.cosh()
                    + x.tanh() * (y * y + 0.3).powf(2.5)
            }
        );
        agree!("relativistic: not quadratic in q̇", |t, q, v| {
            let w = (v[0] * v[0] + v[1] * v[1] * q[0].cos().powi(2)) * 0.01 + t * 0.001;
            -(-w + 1.0).sqrt() * 3.0 + v[0].powi(3) * q[1]
        });
        agree!("recip and quotient", |t, q, v| (q[0] * v[1] + 2.0).recip()
            + (v[0] + 3.0) / (q[1] * v[0] + 1.7)
            + v[1] / (q[0] + 3.0)
            + v[0] / D::from(1.5)
            + t / (v[0] * v[0] + 1.0));
        agree!("tan, asin, acos, atan", |_t, q, v| (q[0] * v[1]).tan()
            + (v[0] * v[1] * 0.1).asin()
            + (q[0] * q[1]).acos()
            + (q[1] * v[0]).atan());
        agree!("sinh, asinh, acosh, atanh", |_t, q, v| (q[0] * v[1]).sinh()
            + (v[0] * q[1]).asinh()
            + (v[0] * v[1] + 3.0).acosh()
            + (q[0] * v[1] * 0.2).atanh());
        agree!("cbrt and the logarithms", |_t, q, v| (q[0] * v[1] + 2.0)
            .cbrt()
            + (v[0] * v[1] + 7.0).log(3.0)
            + (v[0] * v[0] + 1.0).log2()
            + (q[1] * q[1] + 1.0).log10()
            + (q[0] * v[1] * 0.1).ln_1p());
        agree!("exp2, exp_m1", |t, q, v| (q[0] * v[1]).exp2()
            + (v[0] - q[1] * t).exp_m1());
        agree!("powi", |_t, q, v| (q[0] * v[1] + 2.0).powi(-3)
            + v[0].powi(5)
            + q[1].powi(2)
            + v[0].powi(0)
            + v[1].powi(1));
        agree!("powf branches", |_t, q, v| (q[0] * v[1] + 2.0).powf(-1.5)
            + (v[0] * v[0] + 1.0).powf(2.0)
            + (v[1] * v[1] + 1.0).powf(3.0)
            + (q[0] * q[0] + 1.0).powf(0.0)
            + (v[1] * v[1] + 0.5).powf(1.0));
        agree!("powd, mul_add, scale", |_t, q, v| (v[0] * v[0] + 2.0)
            .powd(q[1])
            + v[0].mul_add(v[1], q[0] * q[0])
            + (v[0] * q[1]) * D::from(3.0)
            + v[1].scale(
                &D::InnerDual::from_f64(2.5).unwrap_or(D::InnerDual::zero())
            ));
        agree!("abs, signum", |_t, q, v| (q[0] * v[1]).abs()
            + (v[0] - v[1]).signum() * v[0]);
        agree!("assign and scalar operators", |t, q, v| {
            let mut c = v[0] * v[1];
            c += 2.0;
            c -= 0.5;
            c *= 3.0;
            c /= 1.5;
            let mut d = q[0];
            d *= v[1];
            d /= q[1] + 2.0;
            d += v[1];
            d -= t;
            let mut e = v[0];
            e += q[0];
            e -= v[1] * v[1];
            e *= q[1];
            e /= v[0] + 3.0;
            c + d + e - 1.0 + v[0] / 2.0 - (q[0] * v[1]) - v[0] - (-v[1])
        });
        agree!("sum, product, inv, constants", |t, q, v| [
            v[0],
            q[1],
            v[0] * v[1]
        ]
        .iter()
        .copied()
        .sum::<D>()
            + [v[0] + 1.0, q[1] + 2.0, t + 3.0]
                .iter()
                .copied()
                .product::<D>()
            + (v[0] * v[0] + v[1] + 3.0).inv()
            + D::from_f64(2.0).unwrap_or(D::zero()) * v[1]
            + D::one());
    }

    /// The orders follow the arithmetic: constants, configuration, affine, full.
    #[test]
    fn orders_follow_the_arithmetic() {
        let c = Jet::from(2.0);
        let q = Jet::coordinate(0.3, 0, 1.0);
        let v = Jet::velocity(0.5, 1);
        assert_eq!((c * c + 1.0).parts.order(), CONSTANT);
        assert_eq!((q.sin() * c).parts.order(), CONFIGURATION);
        assert_eq!((v * q.cos() + q).parts.order(), AFFINE);
        assert_eq!((v * v).parts.order(), FULL);
        assert_eq!(v.sqrt().parts.order(), FULL);
        assert_eq!((v / q).parts.order(), AFFINE);
        assert_eq!((q / v).parts.order(), FULL);
    }

    /// Constants through functions with an infinite derivative there stay constants.
    #[test]
    fn constants_stay_constants_where_the_derivative_is_infinite() {
        let x = Jet::velocity(0.3, 0);
        for c in [
            Jet::from(0.0).sqrt(),
            Jet::from(1.0).acos(),
            Jet::from(0.0).cbrt(),
        ] {
            let y = x * c + c;
            assert_eq!(c.parts.order(), CONSTANT);
            assert!(y.parts.g().iter().all(|g| g.is_finite()), "{y}");
            assert!(y.hessian().iter().all(|g| g.is_finite()), "{y}");
        }
    }

    /// The mismatch measure can fail: a wrong entry of the Hessian or of `gs` is seen.
    #[test]
    fn a_wrong_part_is_seen() {
        let point = (0.2, [0.3, 0.7], [1.1, -0.4]);
        let (t, q, qd) = point;
        let make = |h: f64, g: f64| {
            let mut jet =
                Jet::velocity(qd[0], 0) * Jet::velocity(qd[1], 1) * Jet::coordinate(q[0], 0, qd[0]);
            if let Some(m) = jet.parts.h.as_mut() {
                m[(0, 1)] += h;
            }
            if let Some(v) = jet.parts.vel.as_mut() {
                v.gs[1] += g;
            }
            jet
        };
        let hess = Dual2SVec64::<2>::from_re(qd[0]).derivative(0)
            * Dual2SVec64::<2>::from_re(qd[1]).derivative(1)
            * Dual2SVec64::<2>::from_re(q[0]);
        let grad = DualSVec64::<2>::from_re(qd[0])
            * DualSVec64::<2>::from_re(qd[1])
            * DualSVec64::<2>::from_re(q[0]).derivative(0);
        let dir = Dir::from_re(Dual::new(qd[0], 0.0)).derivative(0)
            * Dir::from_re(Dual::new(qd[1], 0.0)).derivative(1)
            * Dir::from_re(Dual::new(q[0], qd[0]));
        let _ = t;
        assert!(mismatch(&make(0.0, 0.0), &hess, &grad, &dir) < 1e-15);
        assert!(mismatch(&make(1e-9, 0.0), &hess, &grad, &dir) > 1e-11);
        assert!(mismatch(&make(0.0, 1e-9), &hess, &grad, &dir) > 1e-11);
    }
}
