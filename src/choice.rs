//! Closed sets of named options (a lumped method, a damping model, a fault member, a model, a
//! sweep design, ...): each is an enum declared with [`choice!`](crate::choice!), which owns
//! its names. Serde, the parameter registry, `gearsweep params`, the dataset dictionaries and
//! the messages all read them from [`Choice`], so a name is spelled once, in the enum's own
//! file (`tests/integration/architecture.rs` checks it).

/// An enum whose options each have one name (in specs, on the command line, in columns).
pub trait Choice: Copy + Eq + Sized + 'static {
    /// Every option and its name, in order (the order of listings and of dictionary keys).
    const OPTIONS: &'static [(Self, &'static str)];
    /// The names alone, in the order of [`Choice::OPTIONS`].
    const NAMES: &'static [&'static str];

    /// The option's name.
    fn name(self) -> &'static str {
        Self::OPTIONS
            .iter()
            .find(|(v, _)| *v == self)
            .map_or("", |(_, n)| n)
    }

    /// The option's position in [`Choice::OPTIONS`].
    fn index(self) -> usize {
        // Every option is listed by the macro, so the search always succeeds.
        Self::OPTIONS
            .iter()
            .position(|(v, _)| *v == self)
            .unwrap_or(0)
    }

    /// The option of a name (exact, case-sensitive).
    fn from_name(name: &str) -> Option<Self> {
        Self::OPTIONS
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(v, _)| *v)
    }

    /// Every option, in order.
    fn all() -> impl Iterator<Item = Self> {
        Self::OPTIONS.iter().map(|(v, _)| *v)
    }

    /// The names joined for messages and help texts: `a | b | c`.
    fn listing() -> String {
        Self::NAMES.join(" | ")
    }
}

/// Declares a [`Choice`] enum: its variants each with their name, and the traits that read
/// them (`Serialize` and `Deserialize` as the name, `Display`).
///
/// ```
/// use gearsweep::choice::Choice;
///
/// gearsweep::choice! {
///     /// How a fruit is served.
///     #[derive(Default)]
///     pub enum Serving {
///         /// Whole.
///         #[default]
///         Whole = "whole",
///         /// In slices.
///         Sliced = "in-slices",
///     }
/// }
///
/// assert_eq!(Serving::Sliced.as_str(), "in-slices");
/// assert_eq!(Serving::from_name("whole"), Some(Serving::Whole));
/// assert_eq!(Serving::NAMES, ["whole", "in-slices"]);
/// assert_eq!(Serving::default().index(), 0);
/// ```
#[macro_export]
macro_rules! choice {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$vmeta:meta])* $variant:ident = $text:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        $vis enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $crate::choice::Choice for $name {
            const OPTIONS: &'static [(Self, &'static str)] = &[ $( ($name::$variant, $text) ),+ ];
            const NAMES: &'static [&'static str] = $name::NAMES;

            fn name(self) -> &'static str {
                self.as_str()
            }

            // Fieldless variants count from 0 in declaration order, the order of OPTIONS.
            fn index(self) -> usize {
                self as usize
            }
        }

        // Not every choice uses every helper.
        #[allow(dead_code)]
        impl $name {
            /// Every option's name, in order (see [`Choice`](crate::choice::Choice)).
            pub const NAMES: &'static [&'static str] = &[ $( $text ),+ ];

            /// The option's name.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $( $name::$variant => $text ),+
                }
            }

            /// The option of a name (exact, case-sensitive).
            pub fn from_name(name: &str) -> Option<Self> {
                <Self as $crate::choice::Choice>::from_name(name)
            }

            /// Every option, in order.
            pub fn all() -> impl Iterator<Item = Self> {
                <Self as $crate::choice::Choice>::all()
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl ::serde::Serialize for $name {
            fn serialize<S: ::serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.as_str())
            }
        }

        impl<'de> ::serde::Deserialize<'de> for $name {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                d.deserialize_str($crate::choice::NameVisitor::<$name>::default())
            }
        }
    };
}

/// Reads a [`Choice`] from its name; an unknown name is serde's `unknown variant` error with
/// the names expected.
#[doc(hidden)]
pub struct NameVisitor<T>(std::marker::PhantomData<T>);

impl<T> Default for NameVisitor<T> {
    fn default() -> Self {
        NameVisitor(std::marker::PhantomData)
    }
}

impl<T: Choice> serde::de::Visitor<'_> for NameVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "one of `{}`", T::NAMES.join("`, `"))
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<T, E> {
        T::from_name(v).ok_or_else(|| E::unknown_variant(v, T::NAMES))
    }
}

#[cfg(test)]
mod tests {
    use super::Choice;

    crate::choice! {
        /// A test choice.
        #[derive(Default)]
        pub enum Fruit {
            /// First.
            #[default]
            Apple = "apple",
            /// Second, with a dash.
            BloodOrange = "blood-orange",
        }
    }

    #[derive(Debug, serde::Deserialize, serde::Serialize)]
    struct Holder {
        f: Fruit,
    }

    #[test]
    fn names_round_trip_through_serde_and_the_trait() {
        for (i, f) in Fruit::all().enumerate() {
            assert_eq!(f.index(), i);
            assert_eq!(Fruit::from_name(f.name()), Some(f));
            let text = toml::to_string(&Holder { f }).unwrap();
            assert_eq!(text.trim(), format!("f = \"{}\"", f.name()));
            let back: Holder = toml::from_str(&text).unwrap();
            assert!(back.f == f);
        }
        assert_eq!(Fruit::default(), Fruit::Apple);
        assert_eq!(Fruit::BloodOrange.to_string(), "blood-orange");
        assert_eq!(Fruit::listing(), "apple | blood-orange");
        assert_eq!(Fruit::from_name("Apple"), None);
    }

    #[test]
    fn an_unknown_or_mistyped_name_is_serdes_error() {
        let e = toml::from_str::<Holder>("f = \"pear\"")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown variant `pear`, expected `apple` or `blood-orange`"),
            "{e}"
        );
        let e = toml::from_str::<Holder>("f = 3").unwrap_err().to_string();
        assert!(e.contains("expected one of `apple`, `blood-orange`"), "{e}");
    }
}
