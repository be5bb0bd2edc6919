//! Scene files: the TOML schema shared by the tests, the tools and the
//! README, parsed into a validated [`Scene`] (feature `scene-file`).
//!
//! ```toml
//! width = 160                     # cols, 1..=16384
//! height = 120                    # rows, 1..=16384
//! ambient = [1.0, 1.0, 1.0]       # Ia, each in [0, 1]
//! background = [0.0, 0.0, 0.0]    # optional, default black
//! [camera]                        # optional; defaults are the lecture's
//! eye = [0.0, 0.0, -1.0]
//! view_plane = [[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [-1.0, -1.0, 0.0]]  # TL, TR, BR, BL
//! [[sphere]]                      # repeat, up to SCENE_FILE_CAPACITY times
//! center = [0.0, 0.0, 3.0]
//! radius = 1.0
//! ambient = [0.8, 0.2, 0.4]       # rho_a, each in [0, 1]
//! diffuse = [0.8, 0.2, 0.4]       # rho_d, each in [0, 1]; optional, default 0 (ambient only)
//! [[light]]                       # optional; repeat, up to SCENE_FILE_LIGHTS times
//! position = [4.0, -2.0, 0.5]
//! intensity = [0.8, 0.8, 0.8]     # Ip, each in [0, 1]
//! ```
//!
//! A file with no `[[light]]`, or whose spheres all have `diffuse = 0`,
//! renders exactly as the ambient-only model; the lit model and its rules
//! (hard shadows, the hit sphere left out of its own shadow test) are on
//! [`Scene`].
//!
//! Every refusal is one line that names the problem: a TOML syntax or
//! schema error gives the line, the column and the key path
//! (`sphere[2].radius`); a value the scene refuses gives the field and the
//! value, worded by [`SceneError`]'s `Display`.

use std::fmt;
use std::marker::PhantomData;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde::de::{self, Deserializer, IgnoredAny, SeqAccess, Visitor};
use toml::de::{DeTable, DeValue};

use crate::camera::lecture_values;
use crate::error::{Field, SceneError};
use crate::scene::Scene;
use crate::validate::check_unit_color;
use crate::vector::Vec3;

/// How many spheres a scene file may hold.
pub const SCENE_FILE_CAPACITY: usize = 64;

/// How many point lights (`[[light]]`) a scene file may hold: 8, more than
/// any scene here uses (the lit bench has two), while a [`FileScene`]'s
/// light list stays small (8 positions and intensities). A ninth light is
/// refused with [`SceneError::LightCapacityExceeded`].
pub const SCENE_FILE_LIGHTS: usize = 8;

/// A scene as read from a file: in `f64`, the format that holds every valid
/// input, to be converted with [`Scene::to_format`] for rendering. It has
/// room for [`SCENE_FILE_CAPACITY`] spheres and [`SCENE_FILE_LIGHTS`]
/// lights; [`Scene::is_lit`] says whether it uses any.
pub type FileScene = Scene<f64, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS>;

/// Why a scene file was refused.
///
/// `Display` gives one line; [`load_scene`] prefixes the file's path.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFileError {
    path: Option<PathBuf>,
    kind: ErrorKind,
}

/// The part of a [`SceneFileError`] that does not depend on the file name.
#[derive(Debug, Clone, PartialEq)]
enum ErrorKind {
    /// The file could not be read.
    Read(String),
    /// Not TOML at all.
    Syntax {
        line: usize,
        column: usize,
        message: String,
    },
    /// TOML, but not the schema: a missing, unknown or mistyped field.
    Schema {
        position: Option<(usize, usize)>,
        key: Option<String>,
        message: String,
    },
    /// The schema is met but the scene refuses a value.
    Invalid(SceneError),
}

impl SceneFileError {
    /// The scene's own refusal, if the file is well-formed TOML of the
    /// right schema but a value is invalid.
    pub fn scene_error(&self) -> Option<&SceneError> {
        match &self.kind {
            ErrorKind::Invalid(e) => Some(e),
            _ => None,
        }
    }

    /// The 1-based line and column of a TOML syntax or schema error.
    pub fn position(&self) -> Option<(usize, usize)> {
        match self.kind {
            ErrorKind::Syntax { line, column, .. } => Some((line, column)),
            ErrorKind::Schema { position, .. } => position,
            _ => None,
        }
    }

    /// The file the error is about, when it came from [`load_scene`].
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }
}

impl fmt::Display for SceneFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(path) = &self.path {
            write!(f, "{}: ", path.display())?;
        }
        match &self.kind {
            ErrorKind::Read(message) => {
                write!(f, "cannot read the scene file: {}", one_line(message))
            }
            ErrorKind::Syntax {
                line,
                column,
                message,
            } => {
                write!(
                    f,
                    "line {line}, column {column}: TOML syntax error: {}",
                    one_line(message)
                )
            }
            ErrorKind::Schema {
                position,
                key,
                message,
            } => {
                if let Some((line, column)) = position {
                    write!(f, "line {line}, column {column}: ")?;
                }
                if let Some(key) = key {
                    write!(f, "{key}: ")?;
                }
                f.write_str(&one_line(message))
            }
            ErrorKind::Invalid(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SceneFileError {}

impl From<SceneError> for SceneFileError {
    fn from(e: SceneError) -> Self {
        Self {
            path: None,
            kind: ErrorKind::Invalid(e),
        }
    }
}

/// Messages from the TOML parser are single lines today; this keeps the
/// one-line promise if one ever is not.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Reads and validates the scene file at `path`; errors name the file.
pub fn load_scene(path: &Path) -> Result<FileScene, SceneFileError> {
    let with_path = |kind| SceneFileError {
        path: Some(path.to_path_buf()),
        kind,
    };
    let text =
        std::fs::read_to_string(path).map_err(|e| with_path(ErrorKind::Read(e.to_string())))?;
    parse_scene(&text).map_err(|e| with_path(e.kind))
}

/// Parses and validates a scene file's text.
///
/// ```
/// let scene = fixray::parse_scene("width = 4\nheight = 3\nambient = [1, 1, 1]\n[[sphere]]\ncenter = [0, 0, 3]\nradius = 1\nambient = [0.5, 0.5, 0.5]\n")?;
/// assert_eq!(scene.spheres().len(), 1);
/// assert_eq!(scene.camera().width(), 4);
///
/// let err = fixray::parse_scene("width = 4\nheight = 3\nambient = [1, 1, 1]\n[[sphere]]\ncenter = [0, 0, 3]\nradius = -1\nambient = [0.5, 0.5, 0.5]\n").unwrap_err();
/// assert_eq!(err.to_string(), "sphere[0].radius = -1: a radius must be greater than 0");
/// # Ok::<(), fixray::SceneFileError>(())
/// ```
pub fn parse_scene(text: &str) -> Result<FileScene, SceneFileError> {
    let root = DeTable::parse(text).map_err(|e| {
        let (line, column) = line_column(text, e.span().map_or(text.len(), |s| s.start));
        SceneFileError {
            path: None,
            kind: ErrorKind::Syntax {
                line,
                column,
                message: e.message().to_owned(),
            },
        }
    })?;
    // The deserializer consumes the tree; a copy maps error spans to keys.
    let tree = DeValue::Table(root.get_ref().clone());
    let file = SceneToml::deserialize(toml::de::Deserializer::from(root)).map_err(|e| {
        // A missing top-level field has an empty span: no position to give.
        let at = e.span().filter(|s| !s.is_empty());
        let position = at.as_ref().map(|s| line_column(text, s.start));
        let key = at.as_ref().and_then(|s| key_path(&tree, s));
        SceneFileError {
            path: None,
            kind: ErrorKind::Schema {
                position,
                key,
                message: e.message().to_owned(),
            },
        }
    })?;
    Ok(file.into_scene()?)
}

/// The 1-based line and column (in characters) of byte `offset`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

/// The keys (`camera.eye`, `sphere[2].radius`) leading to the innermost
/// value whose span holds the error's span.
///
/// Tables opened by a header (`[camera]`, `[[sphere]]`) span only their
/// header, so the search descends into every child rather than only into
/// those whose span holds the error.
fn key_path(value: &DeValue<'_>, error: &Range<usize>) -> Option<String> {
    let holds = |s: Range<usize>| !error.is_empty() && s.start <= error.start && error.end <= s.end;
    let join = |head: String, tail: Option<String>| match tail {
        Some(tail) if tail.starts_with('[') => head + &tail,
        Some(tail) => head + "." + &tail,
        None => head,
    };
    match value {
        DeValue::Table(table) => table.iter().find_map(|(key, child)| {
            let tail = key_path(child.get_ref(), error);
            (tail.is_some() || holds(child.span()) || holds(key.span()))
                .then(|| join(key.get_ref().to_string(), tail))
        }),
        DeValue::Array(items) => items.iter().enumerate().find_map(|(i, item)| {
            let tail = key_path(item.get_ref(), error);
            (tail.is_some() || holds(item.span())).then(|| join(format!("[{i}]"), tail))
        }),
        _ => None,
    }
}

/// The file's top level.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    width: u32,
    height: u32,
    ambient: Vector,
    #[serde(default)]
    background: Option<Vector>,
    #[serde(default)]
    camera: Option<CameraToml>,
    #[serde(default)]
    sphere: Vec<SphereToml>,
    #[serde(default)]
    light: Vec<LightToml>,
}

/// `[camera]`: both fields are required once the table is given, so that a
/// half-specified camera is not silently completed with the lecture's.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraToml {
    eye: Vector,
    view_plane: Array<Vector, 4>,
}

/// One `[[sphere]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereToml {
    center: Vector,
    radius: Number,
    ambient: Vector,
    /// `ρd`; absent means 0, ambient only.
    #[serde(default)]
    diffuse: Option<Vector>,
}

/// One `[[light]]`: both fields are required.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightToml {
    position: Vector,
    intensity: Vector,
}

impl SceneToml {
    /// The scene, through the one conversion ([`Scene::from_f64_values`],
    /// then [`Scene::push_light_values`] for each light), which checks the
    /// values in file order, so that the first bad one is reported, and
    /// names each sphere's and light's index as it makes the error.
    fn into_scene(self) -> Result<FileScene, SceneError> {
        let (eye, view_plane) = match self.camera {
            None => lecture_values(),
            Some(c) => (c.eye.into(), c.view_plane.0.map(Vec3::from)),
        };
        let background = self.background.map_or([0.0; 3], Vector::to_array);
        // A sphere's `ρd` is checked after its other values: the spheres
        // up to the first bad one are converted, so that an earlier error
        // (the camera, an earlier sphere, this sphere's radius) wins.
        let diffuse = |i: usize, s: &SphereToml| {
            s.diffuse.map_or(Ok([0.0; 3]), |d| {
                let d = d.to_array();
                check_unit_color(d, Field::SphereDiffuse(Some(i))).map(|()| d)
            })
        };
        let bad_diffuse = self
            .sphere
            .iter()
            .enumerate()
            .find_map(|(i, s)| diffuse(i, s).err().map(|e| (i, e)));
        let checked = bad_diffuse.map_or(self.sphere.len(), |(i, _)| i + 1);
        let mut scene = Scene::from_f64_values(
            eye,
            view_plane,
            self.width,
            self.height,
            self.ambient.to_array(),
            background,
            self.sphere[..checked]
                .iter()
                .map(|s| (s.center.into(), s.radius.0, s.ambient.to_array())),
        )?;
        if let Some((_, e)) = bad_diffuse {
            return Err(e);
        }
        for (i, (sphere, given)) in scene.spheres_mut().iter_mut().zip(&self.sphere).enumerate() {
            *sphere = sphere.with_checked_diffuse(diffuse(i, given)?);
        }
        for light in self.light {
            scene.push_light_values(light.position.into(), light.intensity.to_array())?;
        }
        Ok(scene)
    }
}

/// A number: a TOML float or integer (`radius = 1` means 1.0).
#[derive(Debug, Clone, Copy)]
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NumberVisitor;
        impl Visitor<'_> for NumberVisitor {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Number, E> {
                // Rounds beyond 2^53, where no fixed format reaches anyway.
                Ok(Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
        }
        deserializer.deserialize_any(NumberVisitor)
    }
}

/// Exactly three numbers.
#[derive(Debug, Clone, Copy)]
struct Vector(Array<Number, 3>);

impl<'de> Deserialize<'de> for Vector {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Array::deserialize(deserializer).map(Vector)
    }
}

impl Vector {
    fn to_array(self) -> [f64; 3] {
        self.0.0.map(|n| n.0)
    }
}

impl From<Vector> for Vec3<f64> {
    fn from(v: Vector) -> Self {
        let [x, y, z] = v.to_array();
        Vec3::new(x, y, z)
    }
}

/// What an array holds, for the error message ("expected 3 numbers").
trait Element {
    /// The plural noun.
    const PLURAL: &'static str;
}

impl Element for Number {
    const PLURAL: &'static str = "numbers";
}

impl Element for Vector {
    const PLURAL: &'static str = "vectors of 3 numbers";
}

/// An array of exactly `K` elements: fewer or more is an error (serde's own
/// arrays do not refuse extra elements with every deserializer).
#[derive(Debug, Clone, Copy)]
struct Array<T, const K: usize>([T; K]);

impl<'de, T: Deserialize<'de> + Element + Copy + Default, const K: usize> Deserialize<'de>
    for Array<T, K>
{
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ArrayVisitor<T, const K: usize>(PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Element + Copy + Default, const K: usize> Visitor<'de>
            for ArrayVisitor<T, K>
        {
            type Value = Array<T, K>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of {K} {}", T::PLURAL)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = [T::default(); K];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                // Count the extra elements, for the message.
                let mut len = K;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    len += 1;
                }
                if len == K {
                    Ok(Array(out))
                } else {
                    Err(de::Error::invalid_length(len, &self))
                }
            }
        }
        deserializer.deserialize_seq(ArrayVisitor(PhantomData))
    }
}

impl Default for Number {
    fn default() -> Self {
        Number(0.0)
    }
}

impl Default for Vector {
    fn default() -> Self {
        Vector(Array([Number::default(); 3]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Field;
    use crate::{Camera, Sphere};

    const HEADER: &str = "width = 8\nheight = 6\nambient = [1.0, 1.0, 1.0]\n";
    const SPHERE: &str =
        "[[sphere]]\ncenter = [0.0, 0.0, 3.0]\nradius = 1.0\nambient = [0.8, 0.2, 0.4]\n";

    /// The error message for `text`, which must be refused.
    fn refusal(text: &str) -> String {
        match parse_scene(text) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => {
                let message = e.to_string();
                assert!(!message.contains('\n'), "not one line: {message:?}");
                message
            }
        }
    }

    /// The scene error for `text`, which must be well-formed but invalid.
    fn invalid(text: &str) -> SceneError {
        match parse_scene(text) {
            Err(e) => *e
                .scene_error()
                .unwrap_or_else(|| panic!("not a scene error: {e}")),
            Ok(_) => panic!("accepted:\n{text}"),
        }
    }

    #[test]
    fn minimal_file_takes_the_defaults() {
        let scene = parse_scene(&format!("{HEADER}{SPHERE}")).unwrap();
        assert_eq!(scene.camera(), &Camera::lecture(8, 6).unwrap());
        assert_eq!(scene.background(), [0.0; 3]);
        assert_eq!(scene.ambient(), [1.0; 3]);
        assert_eq!(
            scene.spheres(),
            &[Sphere::new(Vec3::new(0.0, 0.0, 3.0), 1.0, [0.8, 0.2, 0.4]).unwrap()]
        );
        // No sphere at all is a valid (background-only) scene.
        assert!(parse_scene(HEADER).unwrap().spheres().is_empty());
    }

    #[test]
    fn integers_are_numbers() {
        let text = "width = 2\nheight = 2\nambient = [1, 1, 1]\nbackground = [0, 1, 0]\n\
                    [camera]\neye = [0, 0, -2]\nview_plane = [[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0]]\n\
                    [[sphere]]\ncenter = [0, 0, 3]\nradius = 1\nambient = [1, 0, 0]\n";
        let scene = parse_scene(text).unwrap();
        assert_eq!(scene.camera().eye(), Vec3::new(0.0, 0.0, -2.0));
        assert_eq!(scene.background(), [0.0, 1.0, 0.0]);
        assert_eq!(scene.spheres()[0].radius(), 1.0);
    }

    #[test]
    fn missing_fields_are_named() {
        assert_eq!(
            refusal("width = 8\nambient = [1.0, 1.0, 1.0]\n"),
            "missing field `height`"
        );
        let no_radius = format!(
            "{HEADER}{SPHERE}[[sphere]]\ncenter = [0.0, 0.0, 3.0]\nambient = [0.8, 0.2, 0.4]\n"
        );
        assert_eq!(
            refusal(&no_radius),
            "line 8, column 1: sphere[1]: missing field `radius`"
        );
        let half_camera = format!("{HEADER}[camera]\neye = [0.0, 0.0, -1.0]\n");
        assert_eq!(
            refusal(&half_camera),
            "line 4, column 1: camera: missing field `view_plane`"
        );
    }

    #[test]
    fn misspelt_fields_are_refused() {
        let message = refusal(&format!("{HEADER}{}", SPHERE.replace("radius", "radus")));
        assert!(
            message.starts_with(
                "line 6, column 1: sphere[0].radus: unknown field `radus`, expected one of"
            ),
            "{message}"
        );
        let message = refusal(&HEADER.replace("height", "heigth"));
        assert!(message.contains("unknown field `heigth`"), "{message}");
        let message = refusal(&format!(
            "{HEADER}[camera]\neye = [0.0, 0.0, -1.0]\nview = 1\n"
        ));
        assert!(
            message.contains("camera.view: unknown field `view`"),
            "{message}"
        );
    }

    #[test]
    fn wrong_types_are_refused() {
        let message = refusal(&format!(
            "{HEADER}{}",
            SPHERE.replace("radius = 1.0", "radius = \"big\"")
        ));
        assert_eq!(
            message,
            "line 6, column 10: sphere[0].radius: invalid type: string \"big\", expected a number"
        );
        let message = refusal(&HEADER.replace("width = 8", "width = 8.5"));
        assert!(
            message.starts_with("line 1, column 9: width: invalid type: floating point `8.5`"),
            "{message}"
        );
        let message = refusal(&HEADER.replace("ambient = [1.0, 1.0, 1.0]", "ambient = 1.0"));
        assert!(
            message.contains(
                "ambient: invalid type: floating point `1.0`, expected an array of 3 numbers"
            ),
            "{message}"
        );
        let message = refusal(&HEADER.replace("width = 8", "width = -8"));
        assert!(
            message.contains("width: invalid value: integer `-8`"),
            "{message}"
        );
    }

    #[test]
    fn vectors_need_exactly_three_numbers() {
        let two = refusal(&HEADER.replace("[1.0, 1.0, 1.0]", "[1.0, 1.0]"));
        assert_eq!(
            two,
            "line 3, column 11: ambient: invalid length 2, expected an array of 3 numbers"
        );
        let four = refusal(&format!(
            "{HEADER}{}",
            SPHERE.replace("[0.0, 0.0, 3.0]", "[0.0, 0.0, 3.0, 4.0]")
        ));
        assert_eq!(
            four,
            "line 5, column 10: sphere[0].center: invalid length 4, expected an array of 3 numbers"
        );
        let corner = "[camera]\neye = [0, 0, -1]\nview_plane = [[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1]]\n";
        let message = refusal(&format!("{HEADER}{corner}"));
        assert_eq!(
            message,
            "line 6, column 50: camera.view_plane[3]: invalid length 2, expected an array of 3 numbers"
        );
        let three_corners =
            "[camera]\neye = [0, 0, -1]\nview_plane = [[-1, 1, 0], [1, 1, 0], [1, -1, 0]]\n";
        assert!(
            refusal(&format!("{HEADER}{three_corners}"))
                .contains("invalid length 3, expected an array of 4 vectors")
        );
    }

    #[test]
    fn non_finite_values_are_refused() {
        let nan = format!("{HEADER}{}", SPHERE.replace("radius = 1.0", "radius = nan"));
        assert_eq!(
            invalid(&nan),
            SceneError::NotFinite {
                field: Field::SphereRadius(Some(0))
            }
        );
        assert_eq!(
            refusal(&nan),
            "sphere[0].radius: NaN or infinity is not allowed"
        );
        let inf = format!(
            "{HEADER}{SPHERE}{}",
            SPHERE.replace("[0.0, 0.0, 3.0]", "[0.0, -inf, 3.0]")
        );
        assert_eq!(
            invalid(&inf),
            SceneError::NotFinite {
                field: Field::SphereCenter(Some(1))
            }
        );
        let eye = format!(
            "{HEADER}[camera]\neye = [0, 0, +inf]\nview_plane = [[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0]]\n"
        );
        assert_eq!(invalid(&eye), SceneError::NotFinite { field: Field::Eye });
        let light = HEADER.replace("[1.0, 1.0, 1.0]", "[1.0, nan, 1.0]");
        assert_eq!(
            invalid(&light),
            SceneError::NotFinite {
                field: Field::AmbientLight
            }
        );
    }

    #[test]
    fn radius_must_be_positive() {
        let negative = format!(
            "{HEADER}{SPHERE}{SPHERE}{SPHERE}{}",
            SPHERE.replace("radius = 1.0", "radius = -1")
        );
        assert_eq!(
            refusal(&negative),
            "sphere[3].radius = -1: a radius must be greater than 0"
        );
        let zero = format!("{HEADER}{}", SPHERE.replace("radius = 1.0", "radius = 0"));
        assert_eq!(
            invalid(&zero),
            SceneError::NonPositiveRadius {
                field: Field::SphereRadius(Some(0)),
                value: 0.0
            }
        );
    }

    #[test]
    fn colours_must_be_in_the_unit_interval() {
        let rho = format!(
            "{HEADER}{SPHERE}{}",
            SPHERE.replace("[0.8, 0.2, 0.4]", "[0.8, 1.2, 0.4]")
        );
        assert_eq!(
            refusal(&rho),
            "sphere[1].ambient: component 1.2 is outside [0, 1]"
        );
        let light = HEADER.replace("[1.0, 1.0, 1.0]", "[1.0, 1.0, -0.5]");
        assert_eq!(
            invalid(&light),
            SceneError::ColorOutOfRange {
                field: Field::AmbientLight,
                value: -0.5
            }
        );
        let background = format!("{HEADER}background = [2, 0, 0]\n");
        assert_eq!(
            invalid(&background),
            SceneError::ColorOutOfRange {
                field: Field::Background,
                value: 2.0
            }
        );
    }

    #[test]
    fn resolution_limits() {
        for (w, h) in [(0, 6), (8, 0), (16385, 6), (8, 16385)] {
            let text = HEADER
                .replace("width = 8", &format!("width = {w}"))
                .replace("height = 6", &format!("height = {h}"));
            assert_eq!(
                invalid(&text),
                SceneError::ResolutionOutOfRange {
                    width: w,
                    height: h
                }
            );
            assert!(refusal(&text).contains(&format!("resolution {w}x{h}")));
        }
        let largest = HEADER
            .replace("width = 8", "width = 16384")
            .replace("height = 6", "height = 1");
        assert!(parse_scene(&largest).is_ok());
        let huge = HEADER.replace("width = 8", "width = 99999999999");
        assert!(refusal(&huge).contains("width: invalid value: integer `99999999999`"));
    }

    #[test]
    fn capacity_is_64_spheres() {
        let full = format!("{HEADER}{}", SPHERE.repeat(SCENE_FILE_CAPACITY));
        assert_eq!(parse_scene(&full).unwrap().spheres().len(), 64);
        let over = format!("{HEADER}{}", SPHERE.repeat(SCENE_FILE_CAPACITY + 1));
        assert_eq!(
            invalid(&over),
            SceneError::CapacityExceeded { capacity: 64 }
        );
    }

    const LIGHT: &str = "[[light]]\nposition = [4.0, -2.0, 0.5]\nintensity = [0.8, 0.8, 0.8]\n";

    #[test]
    fn lights_and_diffuse_are_read() {
        let lit_sphere = SPHERE.replace(
            "[0.8, 0.2, 0.4]\n",
            "[0.8, 0.2, 0.4]\ndiffuse = [0.5, 0.25, 1]\n",
        );
        let second = "[[light]]\nposition = [-3, 4, -2]\nintensity = [0.5, 0.5, 0.6]\n";
        let scene = parse_scene(&format!("{HEADER}{lit_sphere}{SPHERE}{LIGHT}{second}")).unwrap();
        assert_eq!(scene.spheres()[0].diffuse(), [0.5, 0.25, 1.0]);
        // Without `diffuse` a sphere is ambient only, as before.
        assert_eq!(scene.spheres()[1].diffuse(), [0.0; 3]);
        assert!(!scene.spheres()[1].is_diffuse());
        let expected = [
            crate::Light::new(Vec3::new(4.0, -2.0, 0.5), [0.8; 3]).unwrap(),
            crate::Light::new(Vec3::new(-3.0, 4.0, -2.0), [0.5, 0.5, 0.6]).unwrap(),
        ];
        assert_eq!(scene.lights(), &expected);
        assert!(scene.is_lit());
        // The `[[light]]` tables may come anywhere, even before the spheres.
        let early = parse_scene(&format!("{HEADER}{LIGHT}{lit_sphere}")).unwrap();
        assert_eq!(early.lights(), &expected[..1]);
        // Lights alone, or diffuse alone, light nothing.
        assert!(
            !parse_scene(&format!("{HEADER}{SPHERE}{LIGHT}"))
                .unwrap()
                .is_lit()
        );
        let unlit = parse_scene(&format!("{HEADER}{lit_sphere}")).unwrap();
        assert!(unlit.lights().is_empty() && !unlit.is_lit());
    }

    #[test]
    fn light_fields_are_checked_by_the_schema() {
        assert_eq!(
            refusal(&format!("{HEADER}[[light]]\nposition = [0, 0, 0]\n")),
            "line 4, column 1: light[0]: missing field `intensity`"
        );
        assert_eq!(
            refusal(&format!(
                "{HEADER}{LIGHT}[[light]]\nintensity = [1, 1, 1]\n"
            )),
            "line 7, column 1: light[1]: missing field `position`"
        );
        let message = refusal(&format!("{HEADER}{}", LIGHT.replace("intensity", "colour")));
        assert!(
            message.starts_with(
                "line 6, column 1: light[0].colour: unknown field `colour`, expected `position` or `intensity`"
            ),
            "{message}"
        );
        let message = refusal(&format!(
            "{HEADER}{SPHERE}diffuse = [1, 1, 1]\nspecular = 1\n"
        ));
        assert!(
            message.contains("sphere[0].specular: unknown field `specular`, expected one of"),
            "{message}"
        );
        assert_eq!(
            refusal(&format!(
                "{HEADER}{}",
                LIGHT.replace("[4.0, -2.0, 0.5]", "[4.0, -2.0]")
            )),
            "line 5, column 12: light[0].position: invalid length 2, expected an array of 3 numbers"
        );
        assert_eq!(
            refusal(&format!(
                "{HEADER}{}",
                LIGHT.replace("[0.8, 0.8, 0.8]", "0.8")
            )),
            "line 6, column 13: light[0].intensity: invalid type: floating point `0.8`, expected an array of 3 numbers"
        );
        assert_eq!(
            refusal(&format!("{HEADER}{SPHERE}diffuse = \"red\"\n")),
            "line 8, column 11: sphere[0].diffuse: invalid type: string \"red\", expected an array of 3 numbers"
        );
        // `light` is an array of tables, not one table.
        assert!(
            refusal(&format!(
                "{HEADER}[light]\nposition = [0, 0, 0]\nintensity = [1, 1, 1]\n"
            ))
            .contains("light: invalid type: map, expected a sequence"),
        );
    }

    #[test]
    fn light_values_are_checked() {
        let nan = format!("{HEADER}{LIGHT}{}", LIGHT.replace("-2.0", "nan"));
        assert_eq!(
            invalid(&nan),
            SceneError::NotFinite {
                field: Field::LightPosition(Some(1))
            }
        );
        assert_eq!(
            refusal(&nan),
            "light[1].position: NaN or infinity is not allowed"
        );
        let inf = format!("{HEADER}{}", LIGHT.replace("0.5]", "-inf]"));
        assert_eq!(
            refusal(&inf),
            "light[0].position: NaN or infinity is not allowed"
        );
        let bright = format!(
            "{HEADER}{LIGHT}{}",
            LIGHT.replace("[0.8, 0.8, 0.8]", "[0.8, 1.5, 0.8]")
        );
        assert_eq!(
            invalid(&bright),
            SceneError::ColorOutOfRange {
                field: Field::LightIntensity(Some(1)),
                value: 1.5
            }
        );
        assert_eq!(
            refusal(&bright),
            "light[1].intensity: component 1.5 is outside [0, 1]"
        );
        let dark = format!(
            "{HEADER}{}",
            LIGHT.replace("[0.8, 0.8, 0.8]", "[0, 0, -0.1]")
        );
        assert_eq!(
            refusal(&dark),
            "light[0].intensity: component -0.1 is outside [0, 1]"
        );
        let intensity_nan = format!(
            "{HEADER}{}",
            LIGHT.replace("[0.8, 0.8, 0.8]", "[nan, 0, 0]")
        );
        assert_eq!(
            refusal(&intensity_nan),
            "light[0].intensity: NaN or infinity is not allowed"
        );
        // Any finite position is a light, even far away or inside a sphere.
        let far = format!(
            "{HEADER}{SPHERE}{}",
            LIGHT.replace("[4.0, -2.0, 0.5]", "[0, 0, 3]")
        );
        assert_eq!(
            parse_scene(&far).unwrap().lights()[0].position(),
            Vec3::new(0.0, 0.0, 3.0)
        );
    }

    #[test]
    fn diffuse_is_checked_in_file_order() {
        let with = |rho: &str| {
            SPHERE.replace(
                "[0.8, 0.2, 0.4]\n",
                &format!("[0.8, 0.2, 0.4]\ndiffuse = {rho}\n"),
            )
        };
        let bad = format!("{HEADER}{}{}", with("[1, 1, 1]"), with("[0.5, 1.2, 0]"));
        assert_eq!(
            invalid(&bad),
            SceneError::ColorOutOfRange {
                field: Field::SphereDiffuse(Some(1)),
                value: 1.2
            }
        );
        assert_eq!(
            refusal(&bad),
            "sphere[1].diffuse: component 1.2 is outside [0, 1]"
        );
        let nan = format!("{HEADER}{}", with("[nan, 0, 0]"));
        assert_eq!(
            refusal(&nan),
            "sphere[0].diffuse: NaN or infinity is not allowed"
        );
        // The first bad value in file order wins: an earlier sphere's ρd
        // before a later sphere's radius, ...
        let later_radius = format!(
            "{HEADER}{}{}",
            with("[2, 0, 0]"),
            SPHERE.replace("radius = 1.0", "radius = -1")
        );
        assert_eq!(
            refusal(&later_radius),
            "sphere[0].diffuse: component 2 is outside [0, 1]"
        );
        // ... a sphere's own radius and ρa before its ρd, the camera before
        // any sphere, and every sphere before any light.
        let own_radius = format!(
            "{HEADER}{}",
            with("[2, 0, 0]").replace("radius = 1.0", "radius = 0")
        );
        assert_eq!(
            refusal(&own_radius),
            "sphere[0].radius = 0: a radius must be greater than 0"
        );
        let camera = format!(
            "{HEADER}{}[camera]\neye = [0, 0, inf]\nview_plane = [[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0]]\n",
            with("[2, 0, 0]")
        );
        assert_eq!(
            invalid(&camera),
            SceneError::NotFinite { field: Field::Eye }
        );
        let light = format!(
            "{HEADER}{}{}",
            LIGHT.replace("0.5]", "nan]"),
            with("[2, 0, 0]")
        );
        assert_eq!(
            invalid(&light),
            SceneError::ColorOutOfRange {
                field: Field::SphereDiffuse(Some(0)),
                value: 2.0
            }
        );
        // Past the capacity, the capacity error comes at the 65th sphere.
        let over = format!(
            "{HEADER}{}{}",
            SPHERE.repeat(SCENE_FILE_CAPACITY + 1),
            with("[2, 0, 0]")
        );
        assert_eq!(
            invalid(&over),
            SceneError::CapacityExceeded { capacity: 64 }
        );
    }

    #[test]
    fn capacity_is_8_lights() {
        let full = format!("{HEADER}{SPHERE}{}", LIGHT.repeat(SCENE_FILE_LIGHTS));
        assert_eq!(parse_scene(&full).unwrap().lights().len(), 8);
        let over = format!("{HEADER}{SPHERE}{}", LIGHT.repeat(SCENE_FILE_LIGHTS + 1));
        assert_eq!(
            invalid(&over),
            SceneError::LightCapacityExceeded { capacity: 8 }
        );
        assert_eq!(refusal(&over), "too many lights: the scene holds at most 8");
    }

    #[test]
    fn camera_geometry_is_checked() {
        let camera = |eye: &str, plane: &str| {
            format!("{HEADER}[camera]\neye = {eye}\nview_plane = {plane}\n")
        };
        let skewed = camera(
            "[0, 0, -1]",
            "[[-1, 1, 0], [1, 1, 0], [1.5, -1, 0], [-1, -1, 0]]",
        );
        assert!(matches!(
            invalid(&skewed),
            SceneError::NotParallelogram { .. }
        ));
        assert!(refusal(&skewed).starts_with("camera.view_plane is not a parallelogram"));
        let in_plane = camera(
            "[0.5, 3, 0]",
            "[[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0]]",
        );
        assert_eq!(invalid(&in_plane), SceneError::EyeInViewPlane);
        let flat = camera("[0, 0, -1]", "[[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]");
        assert_eq!(invalid(&flat), SceneError::DegenerateViewPlane);
    }

    #[test]
    fn syntax_errors_give_line_and_column() {
        let e = parse_scene(&format!("{HEADER}{SPHERE}radius = = 2\n")).unwrap_err();
        assert_eq!(e.position(), Some((8, 10)), "{e}");
        assert!(
            e.to_string()
                .starts_with("line 8, column 10: TOML syntax error: "),
            "{e}"
        );
        let e = parse_scene("width = 4\nheight = 3\nambient = [1, 1, 1\n").unwrap_err();
        assert!(e.to_string().starts_with("line 3, column "), "{e}");
        // A duplicate key is a TOML error too.
        let e = parse_scene(&format!("{HEADER}width = 9\n")).unwrap_err();
        assert_eq!(e.position().map(|p| p.0), Some(4), "{e}");
        // Not UTF-8 text at all never reaches the parser; arbitrary text never panics.
        for junk in [
            "",
            "\u{0}",
            "[[",
            "=",
            "a.b.c = 1\n[a]\n",
            "sphere = 3",
            "[[sphere]]\n[sphere]",
        ] {
            assert!(parse_scene(junk).is_err(), "{junk:?}");
        }
    }

    #[test]
    fn columns_count_characters() {
        assert_eq!(line_column("ab\ncdé f", 8), (2, 5));
        assert_eq!(line_column("ab", 0), (1, 1));
        assert_eq!(line_column("ab", 99), (1, 3));
    }

    #[test]
    fn load_scene_names_the_file() {
        let missing = Path::new("no/such/scene.toml");
        let e = load_scene(missing).unwrap_err();
        assert_eq!(e.path(), Some(missing));
        assert!(
            e.to_string()
                .starts_with("no/such/scene.toml: cannot read the scene file: "),
            "{e}"
        );
        let dir = std::env::temp_dir().join(format!("fixray-scene-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.toml");
        std::fs::write(
            &bad,
            format!("{HEADER}{}", SPHERE.replace("radius = 1.0", "radius = -1")),
        )
        .unwrap();
        let e = load_scene(&bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{}: sphere[0].radius = -1: a radius must be greater than 0",
                bad.display()
            )
        );
        std::fs::write(&bad, format!("{HEADER}{SPHERE}")).unwrap();
        assert_eq!(load_scene(&bad).unwrap().spheres().len(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
