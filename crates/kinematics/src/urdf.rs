//! Reading a [`ChainDescription`] from a URDF robot description (kinematics only: visuals,
//! collisions, inertia and meshes are ignored).

use glam::{DMat3, DVec3};

use crate::KinematicsError;
use crate::chain::{ChainDescription, Frame, JointDescription};

/// The serial chain of a URDF robot from `base_link` down to `tip_link`, parsed from the
/// URDF's text (never a file: read it yourself).
///
/// The chain's base frame is `base_link`'s frame (identity); its tip is `tip_link`'s origin.
/// Walking the tree from `tip_link` up to `base_link`, each revolute joint becomes a chain
/// joint with its `<origin>`, `<axis>` and `<limit lower upper>`; a fixed joint is folded
/// into the origin of the next revolute joint below it, or into the tip. Per the URDF spec a
/// missing `<origin>` is the identity and a missing `<axis>` is `1 0 0`.
///
/// # Errors
/// - [`KinematicsError::Urdf`]: the text is not well-formed URDF (malformed XML, a missing
///   required attribute).
/// - [`KinematicsError::UnknownLink`]: `base_link` or `tip_link` is not a link of the robot.
/// - [`KinematicsError::NotBelow`]: `tip_link` is not below `base_link` in the tree (or is
///   `base_link` itself).
/// - [`KinematicsError::UrdfJoint`]: a joint on the way is continuous, prismatic, floating,
///   planar or spherical, a revolute joint has no usable `<limit>`, or the chain it gives is
///   invalid (see [`ChainDescription::validate`]).
pub fn chain_from_urdf(
    text: &str,
    base_link: &str,
    tip_link: &str,
) -> Result<ChainDescription, KinematicsError> {
    let robot = parse(text)?;
    check_links(&robot, base_link, tip_link)?;
    let path = path_down(&robot, base_link, tip_link)?;
    let (joints, below_last) = fold_fixed_joints(&path)?;
    if joints.is_empty() {
        return Err(KinematicsError::UrdfJoint {
            joint: format!("{base_link} .. {tip_link}"),
            problem: "the chain between the two links has no revolute joint".into(),
        });
    }
    let tip = match below_last {
        None => Frame::default(),
        Some((r, p)) => Frame::from_parts(r, p),
    };
    let chain = ChainDescription {
        base: Frame::default(),
        joints,
        tip,
    };
    chain.validate().map_err(|e| KinematicsError::UrdfJoint {
        joint: invalid_joint_name(&chain, &e),
        problem: format!("gives an invalid chain: {e}"),
    })?;
    Ok(chain)
}

/// Fixed joints composed: the rotation and the translation they give together.
type Folded = (DMat3, DVec3);

/// Checks that `base_link` and `tip_link` are links of the robot: declared, or named by a
/// joint.
fn check_links(robot: &Robot, base_link: &str, tip_link: &str) -> Result<(), KinematicsError> {
    let is_link = |name: &str| {
        robot.links.iter().any(|l| l == name)
            || robot
                .joints
                .iter()
                .any(|j| j.parent == name || j.child == name)
    };
    for (role, link) in [("base_link", base_link), ("tip_link", tip_link)] {
        if !is_link(link) {
            return Err(KinematicsError::UnknownLink {
                role,
                link: link.to_owned(),
                known: robot.links.join(", "),
            });
        }
    }
    Ok(())
}

/// The joints from `base_link` down to `tip_link`, in that order; at least one.
fn path_down<'r>(
    robot: &'r Robot,
    base_link: &str,
    tip_link: &str,
) -> Result<Vec<&'r Joint>, KinematicsError> {
    let not_below = || KinematicsError::NotBelow {
        base_link: base_link.to_owned(),
        tip_link: tip_link.to_owned(),
    };
    // Up from the tip: each link has at most one parent joint in a tree. The step bound
    // stops a malformed description whose joints form a cycle.
    let mut path = Vec::new();
    let mut link = tip_link;
    while link != base_link {
        if path.len() > robot.joints.len() {
            return Err(not_below());
        }
        let joint = robot
            .joints
            .iter()
            .find(|j| j.child == link)
            .ok_or_else(not_below)?;
        path.push(joint);
        link = &joint.parent;
    }
    if path.is_empty() {
        return Err(not_below());
    }
    path.reverse();
    Ok(path)
}

/// The chain's joints: each revolute joint of `path`, the fixed joints above it folded into its
/// origin; and the fixed joints below the last one, folded (for the tip), if any.
fn fold_fixed_joints(
    path: &[&Joint],
) -> Result<(Vec<JointDescription>, Option<Folded>), KinematicsError> {
    let mut joints = Vec::new();
    // Fixed joints seen since the last revolute one, composed; `None` while there are none,
    // so that a revolute joint's origin is copied exactly rather than recomposed.
    let mut pending: Option<Folded> = None;
    for &joint in path {
        match joint.kind.as_str() {
            "fixed" => {
                let (r, p) = pending.unwrap_or((DMat3::IDENTITY, DVec3::ZERO));
                let origin = joint.origin;
                pending = Some((r * origin.rotation(), p + r * origin.translation()));
            }
            "revolute" => joints.push(revolute(joint, pending.take())?),
            "continuous" => {
                return Err(joint_error(
                    joint,
                    "is continuous (unlimited), but the learner needs joint limits; make it \
                     a revolute joint with <limit lower=\"..\" upper=\"..\">"
                        .into(),
                ));
            }
            other => {
                return Err(joint_error(
                    joint,
                    format!("is {other}, but only revolute and fixed joints are supported"),
                ));
            }
        }
    }
    Ok((joints, pending))
}

/// A revolute joint as a chain joint, with the fixed joints `above` it folded into its origin.
fn revolute(joint: &Joint, above: Option<Folded>) -> Result<JointDescription, KinematicsError> {
    // The spec's defaults for a <limit> without lower or upper are 0.
    let [lower, upper] = joint.limit.unwrap_or([0.0, 0.0]);
    if lower == 0.0 && upper == 0.0 {
        return Err(joint_error(
            joint,
            "has no usable limits: a revolute joint needs <limit lower=\"..\" upper=\"..\"> with lower < upper"
                .into(),
        ));
    }
    let origin = match above {
        None => joint.origin,
        Some((r, p)) => Frame::from_parts(
            r * joint.origin.rotation(),
            p + r * joint.origin.translation(),
        ),
    };
    Ok(JointDescription {
        name: joint.name.clone(),
        origin,
        axis: joint.axis,
        limits: [lower, upper],
    })
}

/// A problem of URDF joint `joint`.
fn joint_error(joint: &Joint, problem: String) -> KinematicsError {
    KinematicsError::UrdfJoint {
        joint: joint.name.clone(),
        problem,
    }
}

/// The kinematic part of a URDF, as written: its links' names and its joints.
struct Robot {
    links: Vec<String>,
    joints: Vec<Joint>,
}

/// A URDF `<joint>`, with the URDF specification's defaults filled in.
struct Joint {
    name: String,
    /// The `type` attribute: `revolute`, `fixed`, `continuous`, `prismatic`, ...
    kind: String,
    parent: String,
    child: String,
    origin: Frame,
    axis: [f64; 3],
    /// `<limit lower upper>`, where the joint has a `<limit>`.
    limit: Option<[f64; 2]>,
}

fn urdf_error(message: String) -> KinematicsError {
    KinematicsError::Urdf { message }
}

/// An error at `node`'s line.
fn at(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'_, '_>,
    problem: &str,
) -> KinematicsError {
    let row = doc.text_pos_at(node.range().start).row;
    urdf_error(format!("line {row}: {problem}"))
}

fn attribute<'a>(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'a, '_>,
    name: &str,
) -> Result<&'a str, KinematicsError> {
    node.attribute(name).ok_or_else(|| {
        at(
            doc,
            node,
            &format!("<{}> has no `{name}` attribute", node.tag_name().name()),
        )
    })
}

/// `N` numbers separated by white space in attribute `name` of `node`, or `default` where the
/// attribute is missing.
fn numbers<const N: usize>(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'_, '_>,
    name: &str,
    default: [f64; N],
) -> Result<[f64; N], KinematicsError> {
    let Some(text) = node.attribute(name) else {
        return Ok(default);
    };
    let parsed: Vec<f64> = text
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .unwrap_or_default();
    parsed.try_into().map_err(|_| {
        let form = match N {
            1 => "a number".to_owned(),
            _ => format!("{N} numbers separated by spaces"),
        };
        let tag = node.tag_name().name();
        at(
            doc,
            node,
            &format!("<{tag} {name}=\"{text}\"> must be {form}"),
        )
    })
}

/// The links and joints of a URDF's `<robot>`; everything else (visuals, collisions, inertia,
/// materials, transmissions, plugins) is skipped.
fn parse(text: &str) -> Result<Robot, KinematicsError> {
    // Some exporters write a DOCTYPE; roxmltree refuses one unless asked.
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..roxmltree::ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, options)
        .map_err(|e| urdf_error(e.to_string()))?;
    // Elements by local name: a default namespace (Drake's URDFs have one) changes nothing.
    let is = |node: roxmltree::Node<'_, '_>, tag: &str| {
        node.is_element() && node.tag_name().name() == tag
    };
    let root = doc.root_element();
    if !is(root, "robot") {
        return Err(at(
            &doc,
            root,
            &format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            ),
        ));
    }
    let mut robot = Robot {
        links: Vec::new(),
        joints: Vec::new(),
    };
    for node in root.children().filter(roxmltree::Node::is_element) {
        if is(node, "link") {
            robot.links.push(attribute(&doc, node, "name")?.to_owned());
        } else if is(node, "joint") {
            let name = attribute(&doc, node, "name")?;
            let element = |tag: &str| node.children().find(|&c| is(c, tag));
            let link = |tag: &str| match element(tag) {
                Some(e) => attribute(&doc, e, "link"),
                None => Err(at(
                    &doc,
                    node,
                    &format!("joint `{name}` has no <{tag} link=\"..\">"),
                )),
            };
            let origin = match element("origin") {
                Some(o) => Frame {
                    xyz: numbers(&doc, o, "xyz", [0.0; 3])?,
                    rpy: numbers(&doc, o, "rpy", [0.0; 3])?,
                },
                None => Frame::default(),
            };
            robot.joints.push(Joint {
                name: name.to_owned(),
                kind: attribute(&doc, node, "type")?.to_owned(),
                parent: link("parent")?.to_owned(),
                child: link("child")?.to_owned(),
                origin,
                axis: match element("axis") {
                    Some(a) => numbers(&doc, a, "xyz", [1.0, 0.0, 0.0])?,
                    None => [1.0, 0.0, 0.0],
                },
                limit: match element("limit") {
                    Some(l) => Some([
                        numbers(&doc, l, "lower", [0.0])?[0],
                        numbers(&doc, l, "upper", [0.0])?[0],
                    ]),
                    None => None,
                },
            });
        }
    }
    Ok(robot)
}

/// The URDF joint behind a validation error of `joints[i]...`, else the tip.
fn invalid_joint_name(chain: &ChainDescription, e: &KinematicsError) -> String {
    let field = match e {
        KinematicsError::InvalidValue { field, .. }
        | KinematicsError::WrongLength { field, .. } => field.as_str(),
        _ => "",
    };
    field
        .strip_prefix("joints[")
        .and_then(|rest| rest.split(']').next())
        .and_then(|i| i.parse::<usize>().ok())
        .and_then(|i| chain.joints.get(i))
        .map_or_else(|| "(tip)".to_owned(), |j| j.name.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(joints: &str) -> String {
        format!(
            r#"<?xml version="1.0"?>
<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  {joints}
</robot>"#
        )
    }

    const LIM: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

    #[test]
    fn fixed_joints_fold_into_the_next_origin_and_the_tip() {
        let text = robot(&format!(
            r#"<joint name="f1" type="fixed"><parent link="a"/><child link="b"/>
                 <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/></joint>
               <joint name="r" type="revolute"><parent link="b"/><child link="c"/>
                 <origin xyz="1 0 0"/><axis xyz="0 0 1"/>{LIM}</joint>
               <joint name="f2" type="fixed"><parent link="c"/><child link="d"/>
                 <origin xyz="0.5 0 0"/></joint>"#
        ));
        let c = chain_from_urdf(&text, "a", "d").unwrap();
        assert_eq!(c.joints.len(), 1);
        assert_eq!(c.joints[0].name, "r");
        assert_eq!(c.joints[0].limits, [-1.0, 1.0]);
        // f1 turns x into y: r sits at (0, 1, 1).
        let o = c.joints[0].origin.translation();
        assert!((o - DVec3::new(0.0, 1.0, 1.0)).length() < 1e-15, "{o}");
        assert_eq!(c.tip.xyz, [0.5, 0.0, 0.0]);
    }

    #[test]
    fn axis_and_origin_default_per_the_spec() {
        let text = robot(&format!(
            r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/>{LIM}</joint>"#
        ));
        let c = chain_from_urdf(&text, "a", "b").unwrap();
        assert_eq!(c.joints[0].axis, [1.0, 0.0, 0.0]);
        assert_eq!(c.joints[0].origin, Frame::default());
    }

    #[test]
    fn unsupported_joints_are_named() {
        for (kind, says) in [
            ("continuous", "make it a revolute joint"),
            ("prismatic", "is prismatic"),
            ("floating", "is floating"),
            ("planar", "is planar"),
        ] {
            let text = robot(&format!(
                r#"<joint name="j_{kind}" type="{kind}"><parent link="a"/><child link="b"/>{LIM}</joint>"#
            ));
            let e = chain_from_urdf(&text, "a", "b").unwrap_err();
            let m = e.to_string();
            assert!(
                m.contains(&format!("`j_{kind}`")) && m.contains(says),
                "{m}"
            );
        }
    }

    #[test]
    fn missing_limit_is_an_error() {
        let text =
            robot(r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/></joint>"#);
        let m = chain_from_urdf(&text, "a", "b").unwrap_err().to_string();
        assert!(m.contains("`r`") && m.contains("<limit"), "{m}");
    }

    #[test]
    fn bad_links_and_order() {
        let text = robot(&format!(
            r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/>{LIM}</joint>
               <joint name="s" type="revolute"><parent link="a"/><child link="c"/>{LIM}</joint>"#
        ));
        let e = chain_from_urdf(&text, "a", "nope").unwrap_err();
        assert!(
            matches!(
                e,
                KinematicsError::UnknownLink {
                    role: "tip_link",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("`nope`"), "{e}");
        let e = chain_from_urdf(&text, "base", "b").unwrap_err();
        assert!(
            matches!(
                e,
                KinematicsError::UnknownLink {
                    role: "base_link",
                    ..
                }
            ),
            "{e}"
        );
        // Upside down, on a sibling branch, and the same link twice.
        for (base, tip) in [("b", "a"), ("b", "c"), ("a", "a")] {
            let e = chain_from_urdf(&text, base, tip).unwrap_err();
            assert!(
                matches!(e, KinematicsError::NotBelow { .. }),
                "{base} {tip}: {e}"
            );
        }
    }

    #[test]
    fn malformed_xml_is_an_error() {
        let e = chain_from_urdf("<robot name=\"x\"><link name=\"a\">", "a", "b").unwrap_err();
        assert!(matches!(e, KinematicsError::Urdf { .. }), "{e}");
        let e = chain_from_urdf("not xml at all", "a", "b").unwrap_err();
        assert!(matches!(e, KinematicsError::Urdf { .. }), "{e}");
    }

    #[test]
    fn bad_attributes_name_the_line_and_the_expected_form() {
        let cases = [
            (
                r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/>
                 <origin xyz="0 0"/>{LIM}</joint>"#,
                r#"line 5: <origin xyz="0 0"> must be 3 numbers separated by spaces"#,
            ),
            (
                r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/>
                 <limit lower="-1" upper="one"/></joint>"#,
                r#"line 5: <limit upper="one"> must be a number"#,
            ),
            (
                r#"<joint name="r"><parent link="a"/><child link="b"/>{LIM}</joint>"#,
                "line 4: <joint> has no `type` attribute",
            ),
            (
                r#"<joint name="r" type="revolute"><child link="b"/>{LIM}</joint>"#,
                r#"line 4: joint `r` has no <parent link="..">"#,
            ),
        ];
        for (joint, says) in cases {
            let text = robot(&joint.replace("{LIM}", LIM));
            let e = chain_from_urdf(&text, "a", "b").unwrap_err();
            assert!(matches!(e, KinematicsError::Urdf { .. }), "{e}");
            assert!(e.to_string().contains(says), "{e}");
        }
        let e = chain_from_urdf("<model name=\"x\"/>", "a", "b").unwrap_err();
        assert!(e.to_string().contains("not <robot>"), "{e}");
    }

    #[test]
    fn a_default_namespace_and_a_doctype_are_read() {
        let text = robot(&format!(
            r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/>{LIM}</joint>"#
        ))
        .replace(
            "<?xml version=\"1.0\"?>",
            "<?xml version=\"1.0\"?>\n<!DOCTYPE robot>",
        )
        .replace(
            "<robot name=\"t\">",
            "<robot name=\"t\" xmlns=\"http://drake.mit.edu\">",
        );
        assert!(text.contains("DOCTYPE") && text.contains("xmlns"));
        let c = chain_from_urdf(&text, "a", "b").unwrap();
        assert_eq!(c.joints[0].limits, [-1.0, 1.0]);
    }

    #[test]
    fn zero_axis_names_the_urdf_joint() {
        let text = robot(&format!(
            r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/>
                 <axis xyz="0 0 0"/>{LIM}</joint>"#
        ));
        let m = chain_from_urdf(&text, "a", "b").unwrap_err().to_string();
        assert!(m.contains("`r`") && m.contains("joints[0].axis"), "{m}");
    }
}
