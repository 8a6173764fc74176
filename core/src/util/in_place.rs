//! Building the big structures (a trainer is 36-73 MiB, a policy several MiB) where they
//! are to live, a heap box or a `static`, instead of as a value on the stack that is then
//! moved: an unoptimised build keeps such temporaries on the stack and overflows it.
//!
//! This is the one module of the core outside the SIMD kernels with `unsafe`, and all of
//! it is here: the [`Zeroable`] impls for numbers, the writes through raw pointers that
//! the [`in_place!`](crate::in_place!) and [`zeroable!`](crate::zeroable!) macros emit,
//! and `boxed`'s `assume_init`.
//!
//! Why it is sound:
//! - [`Zeroable`] is implemented by hand only for numbers and `bool`, whose all-zero
//!   bytes are `0` / `0.0` / `false`, and for arrays of them; a struct gets it only from
//!   [`zeroable!`](crate::zeroable!), which fails to compile unless it names every field
//!   and every field's type is `Zeroable`.
//! - [`in_place!`](crate::in_place!) fails to compile unless it names every field of the
//!   struct exactly once (a closure destructures `Self` with no `..`), and gives each a
//!   value: zero bytes for a `Zeroable` field, a nested [`InPlace`] initialisation, or a
//!   value written whole. The field's type is inferred from the field, never written by
//!   the caller, and the caller's expressions are evaluated outside the `unsafe` block.
//!   So once the emitted function returns, every field of the slot, hence the slot, is
//!   initialised.
//! - [`InPlace`] is an `unsafe trait`: a safe impl could return without initialising the
//!   slot, so `boxed` trusts only impls emitted by these macros.
#![allow(unsafe_code)]

use core::mem::MaybeUninit;

/// A type whose all-zero bytes are a valid value.
///
/// # Safety
/// Bytes that are all zero must be a valid value of the type. Implement it only
/// through [`zeroable!`](crate::zeroable!) (which checks every field), or here for
/// primitive numbers.
pub unsafe trait Zeroable: Sized {}

macro_rules! zeroable_primitives {
    ($($t:ty),*) => { $(unsafe impl Zeroable for $t {})* };
}
zeroable_primitives!(
    u8, u16, u32, u64, usize, i8, i16, i32, i64, isize, f32, f64, bool
);

unsafe impl<T: Zeroable, const N: usize> Zeroable for [T; N] {}

/// A type that initialises itself in a slot it is handed (see the module doc).
///
/// # Safety
/// `init_in_place` must have initialised all of `slot` when it returns. Implement it only
/// through [`in_place!`](crate::in_place!) or [`zeroable!`](crate::zeroable!).
pub unsafe trait InPlace: Sized {
    /// What the initialisation needs (a trainer's configuration; `()` for most).
    type Args;
    /// Initialises `slot` and returns it as the value.
    fn init_in_place(slot: &mut MaybeUninit<Self>, args: Self::Args) -> &mut Self;
}

/// A `T` built directly in a heap box.
#[cfg(any(feature = "alloc", test))]
pub fn boxed<T: InPlace>(args: T::Args) -> alloc::boxed::Box<T> {
    let mut slot = alloc::boxed::Box::<T>::new_uninit();
    T::init_in_place(&mut slot, args);
    // SAFETY: an `InPlace` impl initialises all of the slot (the trait's contract).
    unsafe { slot.assume_init() }
}

/// Fills `*p` with zero bytes.
///
/// # Safety
/// `p` must be valid for writes and aligned (a field of a slot being initialised).
#[doc(hidden)]
pub unsafe fn zero<T: Zeroable>(p: *mut T) {
    // SAFETY: the caller's pointer is writable; zero bytes are a `T` (`T: Zeroable`).
    unsafe { p.write_bytes(0, 1) }
}

/// The slot `*p` as a `MaybeUninit`, so a nested [`InPlace`] can fill it.
///
/// # Safety
/// `p` must be valid for writes and aligned, and unaliased for the returned lifetime.
#[doc(hidden)]
pub unsafe fn slot<'a, T>(p: *mut T) -> &'a mut MaybeUninit<T> {
    // SAFETY: `MaybeUninit<T>` has `T`'s layout and may hold any bytes.
    unsafe { &mut *p.cast::<MaybeUninit<T>>() }
}

/// `unsafe impl Zeroable` (and [`InPlace`] by zeroing) for a struct all of whose fields
/// are [`Zeroable`]; it fails to compile unless it names every field.
///
/// `zeroable!(impl[generics] Type { field, ... });`
#[macro_export]
macro_rules! zeroable {
    (impl[$($gen:tt)*] $ty:ty { $($f:ident),* $(,)? }) => {
        // SAFETY: the check below names every field and requires each to be Zeroable.
        #[allow(unsafe_code)]
        unsafe impl<$($gen)*> $crate::util::in_place::Zeroable for $ty {}
        impl<$($gen)*> $ty {
            #[allow(dead_code)]
            fn _every_field_zeroable(&self) {
                fn check<T: $crate::util::in_place::Zeroable>(_: &T) {}
                let Self { $($f),* } = self;
                $(check($f);)*
            }
        }
        // SAFETY: zero bytes are a value of the type (it is Zeroable).
        #[allow(unsafe_code)]
        unsafe impl<$($gen)*> $crate::util::in_place::InPlace for $ty {
            type Args = ();
            fn init_in_place(
                slot: &mut ::core::mem::MaybeUninit<Self>,
                _: (),
            ) -> &mut Self {
                // SAFETY: the slot is writable; zero bytes are a `Self`.
                unsafe {
                    $crate::util::in_place::zero(slot.as_mut_ptr());
                    slot.assume_init_mut()
                }
            }
        }
    };
}

/// `unsafe impl InPlace` for a struct, giving every field a value (see the module doc):
///
/// ```text
/// in_place! {
///     impl[A: Arch, const P: usize] Params<A, P>, (_: ()) {
///         zeroed { flat }                       // fields of a Zeroable type
///         nested { }                            // field = (InPlace args)
///         value { n_actions = MAX_ACTIONS, stamp = 0, _arch = PhantomData }
///     }
/// }
/// ```
#[macro_export]
macro_rules! in_place {
    (
        impl[$($gen:tt)*] $ty:ty, ($args:tt: $argty:ty) {
            zeroed { $($z:ident),* $(,)? }
            nested { $($n:ident = ($nargs:expr)),* $(,)? }
            value { $($v:ident = $vexpr:expr),* $(,)? }
        }
    ) => {
        // SAFETY: `init_in_place` gives every field a value (the closure checks that
        // every field is named) before it assumes the slot initialised.
        #[allow(unsafe_code)]
        unsafe impl<$($gen)*> $crate::util::in_place::InPlace for $ty {
            type Args = $argty;
            fn init_in_place(
                slot: &mut ::core::mem::MaybeUninit<Self>,
                $args: $argty,
            ) -> &mut Self {
                // Names every field once: a field added to the struct fails to compile here.
                let _ = |this: &Self| {
                    let Self { $($z: _,)* $($n: _,)* $($v: _,)* } = this;
                };
                // The caller's expressions, evaluated outside the unsafe block.
                $(let $n = $nargs;)*
                $(let $v = $vexpr;)*
                let p = slot.as_mut_ptr();
                // SAFETY: `p` points to the slot, writable and aligned, so each field's
                // place is; zeroed fields are Zeroable (`zero`'s bound), nested ones are
                // filled by their own InPlace, the others written whole; then every field
                // holds a value and so does the slot.
                unsafe {
                    $($crate::util::in_place::zero(&raw mut (*p).$z);)*
                    $($crate::util::in_place::InPlace::init_in_place(
                        $crate::util::in_place::slot(&raw mut (*p).$n),
                        $n,
                    );)*
                    $((&raw mut (*p).$v).write($v);)*
                    slot.assume_init_mut()
                }
            }
        }
    };
}

// Its tests build the learning layer's structures, so they live there
// (`learn::net::in_place_tests`): the util layer imports nothing above it.
