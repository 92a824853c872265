//! Forwarding of [`super::System`] methods from a decorator to the model it wraps.

/// Methods forwarded verbatim to the field `$inner`, one line per method: the body calls
/// the method of the same name on `self.$inner` with the same arguments.
macro_rules! forward_to_inner {
    ($inner:ident: $( fn $name:ident(&self $(, $arg:ident: $ty:ty)* $(,)?) $(-> $ret:ty)?; )*) => {
        $(
            #[inline]
            fn $name(&self $(, $arg: $ty)*) $(-> $ret)? {
                self.$inner.$name($($arg),*)
            }
        )*
    };
}

/// Every [`super::System`] method of a decorator on a model with the same state size `$n`
/// forwarded to the field `$inner`. A method added to the trait is forwarded by adding
/// its line here, for every decorator at once.
macro_rules! forward_system {
    ($inner:ident, $n:tt) => {
        forward_to_inner! { $inner:
            fn coeffs(&self, t: f64) -> Self::Coeffs;
            fn drift(&self, t: f64, c: &Self::Coeffs, x: &State<$n>, out: &mut State<$n>);
            fn drift_into(&self, t: f64, x: &State<$n>, out: &mut State<$n>);
            fn next_discontinuity(&self, t: f64) -> Option<f64>;
            fn observe(&self, t: f64, x: &State<$n>, out: &mut [f64]);
            fn drift_lanes(&self, t: f64, c: &Self::Coeffs, x: [&[f64]; $n], out: [&mut [f64]; $n]);
            fn jvp_into(&self, t: f64, x: &State<$n>, v: &State<$n>, out: &mut State<$n>);
        }
    };
}
