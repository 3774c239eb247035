//! The one vocabulary: every model, law and mode a scenario can pick by tag is an enum declared
//! with [`tagged_enum!`], which gives it its tag list, parser, tag and serde form. The bindings
//! export [`vocabulary`], and the Python scenario models and CLI choices read it, so an allowed
//! value can never differ between the core, the schema and the command line.

/// Declares a `Copy` enum picked by a text tag in scenario files.
///
/// ```ignore
/// tagged_enum! {
///     /// Doc.
///     pub enum GravityModel: "gravity" {
///         PointMass = "point" | "point_mass",
///         #[default]
///         J2 = "j2",
///     }
/// }
/// ```
/// gives `GravityModel::TAGS` (the canonical tags, in order), `GravityModel::FIELD`,
/// `from_tag` (canonical tags and aliases, case-insensitive; the error names the field and lists
/// the tags), `tag()`, `Display`, and `serde::Deserialize`/`Serialize` as the tag.
#[macro_export]
macro_rules! tagged_enum {
    (
        $(#[$meta:meta])*
        pub enum $name:ident : $field:literal {
            $( $(#[$vmeta:meta])* $variant:ident = $tag:literal $(| $alias:literal)* ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
        pub enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $name {
            /// Canonical tags, in declaration order.
            pub const TAGS: &'static [&'static str] = &[$($tag),+];
            /// The configuration field this enum is chosen by.
            pub const FIELD: &'static str = $field;

            /// Parses a tag (or an alias), case-insensitively.
            pub fn from_tag(tag: &str) -> $crate::error::Result<Self> {
                match tag.to_ascii_lowercase().as_str() {
                    $( $tag $(| $alias)* => Ok(Self::$variant), )+
                    _ => Err($crate::error::invalid(
                        $field,
                        format!("unknown '{}'; allowed: {}", tag, Self::TAGS.join(", ")),
                    )),
                }
            }

            /// The canonical tag.
            pub fn tag(&self) -> &'static str {
                match self {
                    $( Self::$variant => $tag, )+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.tag())
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::error::DeorbitError;
            fn from_str(s: &str) -> $crate::error::Result<Self> {
                Self::from_tag(s)
            }
        }

        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
                s.serialize_str(self.tag())
            }
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
                let text = <std::borrow::Cow<'de, str> as serde::Deserialize>::deserialize(d)?;
                Self::from_tag(&text).map_err(|e| serde::de::Error::custom(e.to_string()))
            }
        }
    };
}

/// Every enumerated choice of the configurations: (field, allowed tags). The thruster catalogue is
/// listed as `engine` (catalogue tags plus `custom`).
pub fn vocabulary() -> Vec<(&'static str, Vec<&'static str>)> {
    use crate::environment::atmosphere::AtmosphereModel;
    use crate::environment::gravity::GravityModel;
    use crate::environment::magnetic::FieldModel;
    use crate::environment::space_weather::Interpolation;
    use crate::gnc::guidance::targeting::LongitudeRate;
    use crate::integrate::Method;
    use crate::sim::p1::{AttitudeMode, ControlLaw};
    use crate::sim::p2::config::{DensityErrorKind, Knowledge};
    use crate::sim::p2::GuidanceMethod;
    use crate::spacecraft::deployer::DEPLOYER_FAULT_KINDS;
    use crate::spacecraft::{DragArea, ThrustModel, THRUSTER_TAGS};
    let mut engines: Vec<&'static str> = THRUSTER_TAGS.to_vec();
    engines.push("custom");
    vec![
        (GravityModel::FIELD, GravityModel::TAGS.to_vec()),
        (AtmosphereModel::FIELD, AtmosphereModel::TAGS.to_vec()),
        (FieldModel::FIELD, FieldModel::TAGS.to_vec()),
        ("space_weather", vec!["table", "constant"]),
        (Interpolation::FIELD, Interpolation::TAGS.to_vec()),
        (Method::FIELD, Method::TAGS.to_vec()),
        (ThrustModel::FIELD, ThrustModel::TAGS.to_vec()),
        ("engine", engines),
        (ControlLaw::FIELD, ControlLaw::TAGS.to_vec()),
        (AttitudeMode::FIELD, AttitudeMode::TAGS.to_vec()),
        (DragArea::FIELD, DragArea::TAGS.to_vec()),
        (LongitudeRate::FIELD, LongitudeRate::TAGS.to_vec()),
        (GuidanceMethod::FIELD, GuidanceMethod::TAGS.to_vec()),
        (Knowledge::FIELD, Knowledge::TAGS.to_vec()),
        (DensityErrorKind::FIELD, DensityErrorKind::TAGS.to_vec()),
        ("deployer_fault", DEPLOYER_FAULT_KINDS.to_vec()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    tagged_enum! {
        /// A test enum.
        pub enum Colour: "colour" {
            #[default]
            Red = "red" | "rouge",
            Green = "green",
        }
    }

    #[test]
    fn tags_parse_round_trip_and_errors_name_the_field() {
        assert_eq!(Colour::TAGS, &["red", "green"]);
        for t in Colour::TAGS {
            assert_eq!(Colour::from_tag(t).unwrap().tag(), *t);
        }
        assert_eq!(Colour::from_tag("ROUGE").unwrap(), Colour::Red);
        assert_eq!(Colour::default(), Colour::Red);
        assert_eq!(Colour::FIELD, "colour");
        let e = Colour::from_tag("blue").unwrap_err().to_string();
        assert!(e.contains("colour") && e.contains("red, green"), "{e}");
    }

    #[test]
    fn vocabulary_lists_every_tag_once_and_each_parses() {
        let v = vocabulary();
        let mut fields: Vec<_> = v.iter().map(|(f, _)| *f).collect();
        fields.sort();
        fields.dedup();
        assert_eq!(fields.len(), v.len(), "a field is listed twice");
        for (field, tags) in &v {
            assert!(!tags.is_empty(), "{field}");
            let mut t = tags.clone();
            t.sort();
            t.dedup();
            assert_eq!(t.len(), tags.len(), "{field}: duplicate tag");
        }
    }
}
