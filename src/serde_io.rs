//! Reading and writing with `serde`: what every serialisable type shares.
//!
//! Every document the library writes it reads back equal, and every document it reads is
//! validated: one the library could not have written is refused with `invalid <what>: `
//! and the [`Error`] that names the broken invariant. A type either goes through its
//! public constructor (its checks are the reader's), or is written as derived
//! (`serde(remote = "Self")`) and read back only if its `validate` holds
//! ([`validated_serde!`]).

use nalgebra::{Matrix2, Vector2};
use serde::{Serialize, Serializer};

use crate::check;
use crate::error::{Error, Result};
use nalgebra::SVector;

/// A state (`crate::system::State`, an `SVector<f64, N>`).
type State<const N: usize> = SVector<f64, N>;

/// The error of a refused document: `invalid {what}: ` and the error that says which
/// invariant it breaks.
pub(crate) fn refused<E: serde::de::Error>(what: &str, e: Error) -> E {
    E::custom(format_args!("invalid {what}: {e}"))
}

/// `Serialize` and `Deserialize` for a type whose fields derive them with
/// `serde(remote = "Self")`: written as derived, read back only if its `validate` holds,
/// else `invalid $what: ` and the error that says which invariant fails.
macro_rules! validated_serde {
    ($t:ty, $what:literal) => {
        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(
                &self,
                s: S,
            ) -> core::result::Result<S::Ok, S::Error> {
                <$t>::serialize(self, s)
            }
        }
        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(
                d: D,
            ) -> core::result::Result<Self, D::Error> {
                let v = <$t>::deserialize(d)?;
                v.validate()
                    .map_err(|e| $crate::serde_io::refused($what, e))?;
                Ok(v)
            }
        }
    };
}
pub(crate) use validated_serde;

/// `Deserialize` for a type built from a stored form `$raw` by `$build` (a function
/// `$raw -> Result<$t>` that goes through the type's constructor), else `invalid $what: `
/// and the constructor's error.
macro_rules! constructed_deserialize {
    ($t:ty, $raw:ty, $what:literal, $build:expr) => {
        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(
                d: D,
            ) -> core::result::Result<Self, D::Error> {
                let raw = <$raw as serde::Deserialize>::deserialize(d)?;
                let build: fn($raw) -> $crate::Result<$t> = $build;
                build(raw).map_err(|e| $crate::serde_io::refused($what, e))
            }
        }
    };
}
pub(crate) use constructed_deserialize;

/// States written as arrays of their components.
pub(crate) fn serialize_states<S: Serializer, const N: usize>(
    xs: &[State<N>],
    s: S,
) -> core::result::Result<S::Ok, S::Error> {
    s.collect_seq(xs.iter().map(|x| x.as_slice()))
}

/// States read from arrays of their components, each of length `N`
/// ([`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch), `name`).
pub(crate) fn states<const N: usize>(
    name: &'static str,
    raw: Vec<Vec<f64>>,
) -> Result<Vec<State<N>>> {
    raw.into_iter()
        .map(|v| {
            check::same_len(name, v.len(), N)?;
            Ok(State::<N>::from_column_slice(&v))
        })
        .collect()
}

/// A 2-vector as `[a, b]`.
pub(crate) mod vector2 {
    use super::{Serialize, Serializer, Vector2};
    use serde::{Deserialize, Deserializer};

    pub fn serialize<S: Serializer>(v: &Vector2<f64>, s: S) -> Result<S::Ok, S::Error> {
        [v[0], v[1]].serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector2<f64>, D::Error> {
        let [a, b] = <[f64; 2]>::deserialize(d)?;
        Ok(Vector2::new(a, b))
    }
}

/// A 2 × 2 matrix as its rows `[[a, b], [c, d]]`.
pub(crate) mod matrix2 {
    use super::{Matrix2, Serialize, Serializer};
    use serde::{Deserialize, Deserializer};

    pub fn serialize<S: Serializer>(m: &Matrix2<f64>, s: S) -> Result<S::Ok, S::Error> {
        [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]].serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Matrix2<f64>, D::Error> {
        let [[a, b], [c, e]] = <[[f64; 2]; 2]>::deserialize(d)?;
        Ok(Matrix2::new(a, b, c, e))
    }
}

/// An `f64` as JSON can hold it: a finite value as a number, `±∞` and NaN as the strings
/// `"inf"`, `"-inf"` and `"NaN"` (JSON has no literal for them, and `serde_json` writes
/// them as `null`, which it cannot read back as a number).
pub(crate) mod extended_float {
    use serde::{de, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_f64(*x)
        } else if x.is_nan() {
            s.serialize_str("NaN")
        } else if *x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    struct Visitor;

    impl de::Visitor<'_> for Visitor {
        type Value = f64;
        fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            f.write_str("a number or one of \"inf\", \"-inf\", \"NaN\"")
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
            Ok(v)
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
            Ok(v as f64)
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
            Ok(v as f64)
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
            match v {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "NaN" => Ok(f64::NAN),
                _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
            }
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        d.deserialize_any(Visitor)
    }
}

/// A sequence of `f64` written as [`extended_float`] writes each.
pub(crate) mod extended_floats {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    struct Ext(f64);

    impl Serialize for Ext {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            super::extended_float::serialize(&self.0, s)
        }
    }

    impl<'de> Deserialize<'de> for Ext {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            super::extended_float::deserialize(d).map(Ext)
        }
    }

    pub fn serialize<S: Serializer>(xs: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(xs.iter().map(|&x| Ext(x)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v = Vec::<Ext>::deserialize(d)?;
        Ok(v.into_iter().map(|e| e.0).collect())
    }
}
