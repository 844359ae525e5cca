//! [`MultiBodyDesc`]: a whole multibody (base and links), validated here and flattened for the shim.

use super::bindings as sys;
use super::{Actuation, BodyDesc, IDENTITY_ROT, Joint, LinkDesc, Mass, Real, Shape};
use crate::Error;

/// A Featherstone multibody: a fixed or floating base and a tree of links (each after its parent).
#[derive(Debug, Clone, PartialEq)]
pub struct MultiBodyDesc {
    /// The base is welded to the world (a hand's wrist) instead of floating (an ant's torso).
    pub fixed_base: bool,
    /// Mass, material and shapes of the base (a fixed base may have no mass: `Mass::Total(0.0)`).
    pub base: BodyDesc,
    /// Initial base position (centre of mass) in the world.
    pub base_pos: [Real; 3],
    /// Initial base orientation in the world, `(x, y, z, w)`.
    pub base_rot: [Real; 4],
    /// Non-adjacent links of this multibody collide with each other (adjacent links never do).
    pub self_collision: bool,
    /// Linear damping of the multibody (Bullet's default is 0.04; default here 0).
    pub linear_damping: Real,
    /// Angular damping of the multibody (Bullet's default is 0.04; default here 0).
    pub angular_damping: Real,
    /// The links, each after its parent.
    pub links: Vec<LinkDesc>,
}

impl MultiBodyDesc {
    /// A floating base at `base_pos` without links, no self-collision, no damping.
    pub fn floating(base: BodyDesc, base_pos: [Real; 3]) -> Self {
        Self {
            fixed_base: false,
            base,
            base_pos,
            base_rot: IDENTITY_ROT,
            self_collision: false,
            linear_damping: 0.0,
            angular_damping: 0.0,
            links: Vec::new(),
        }
    }

    /// A base welded to the world at `base_pos` without links.
    pub fn fixed(base: BodyDesc, base_pos: [Real; 3]) -> Self {
        Self { fixed_base: true, ..Self::floating(base, base_pos) }
    }

    /// Number of joint coordinates (revolute joints), in link order.
    pub fn dof(&self) -> usize {
        self.links.iter().filter(|l| matches!(l.joint, Joint::Revolute { .. })).count()
    }

    /// Checks every number and index; the error names the item (`base`, `links[3].shapes[1]`, ...).
    pub fn validate(&self) -> Result<(), Error> {
        finite("base_pos", &self.base_pos)?;
        rotation("base_rot", &self.base_rot)?;
        non_negative("linear_damping", self.linear_damping)?;
        non_negative("angular_damping", self.angular_damping)?;
        validate_body("base", &self.base, self.fixed_base)?;
        for (i, l) in self.links.iter().enumerate() {
            let item = |what: &str| format!("links[{i}].{what}");
            if let Some(p) = l.parent
                && p >= i
            {
                return Err(desc_err(
                    item("parent"),
                    format!("{p}: must be an earlier link (< {i}) or None for the base"),
                ));
            }
            validate_body(&format!("links[{i}]"), &l.body, false)?;
            rotation(&item("frame_rot"), &l.frame_rot)?;
            finite(&item("parent_to_joint"), &l.parent_to_joint)?;
            finite(&item("joint_to_com"), &l.joint_to_com)?;
            if let Joint::Revolute { axis, limits, actuation, damping, armature } = l.joint {
                finite(&item("joint.axis"), &axis)?;
                if axis.iter().map(|a| a * a).sum::<Real>() < 1e-12 {
                    return Err(desc_err(item("joint.axis"), format!("{axis:?}: must be a non-zero vector")));
                }
                if let Some((lo, hi)) = limits
                    && !(lo.is_finite() && hi.is_finite() && lo <= hi)
                {
                    return Err(desc_err(
                        item("joint.limits"),
                        format!("({lo}, {hi}): need finite lower <= upper"),
                    ));
                }
                non_negative(&item("joint.damping"), damping)?;
                non_negative(&item("joint.armature"), armature)?;
                match actuation {
                    Actuation::None => {}
                    Actuation::Torque { max } => non_negative(&item("joint.actuation.max"), max)?,
                    Actuation::Pd { kp, kd, max, limit_stiffness, limit_damping } => {
                        non_negative(&item("joint.actuation.kp"), kp)?;
                        non_negative(&item("joint.actuation.kd"), kd)?;
                        non_negative(&item("joint.actuation.max"), max)?;
                        non_negative(&item("joint.actuation.limit_stiffness"), limit_stiffness)?;
                        non_negative(&item("joint.actuation.limit_damping"), limit_damping)?;
                    }
                    Actuation::Position { kp, kd, max } => {
                        non_negative(&item("joint.actuation.kp"), kp)?;
                        non_negative(&item("joint.actuation.kd"), kd)?;
                        non_negative(&item("joint.actuation.max"), max)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// The flat C description; `links` and `shapes` must outlive its use.
    pub(super) fn flatten(
        &self,
        links: &mut Vec<sys::rsa_link_desc>,
        shapes: &mut Vec<sys::rsa_shape_desc>,
    ) -> sys::rsa_multibody_desc {
        shapes.clear();
        links.clear();
        let base = mass_desc(&self.base, shapes);
        for l in &self.links {
            let body = mass_desc(&l.body, shapes);
            let mut raw = sys::rsa_link_desc {
                parent: l.parent.map_or(-1, |p| p as i32),
                joint: sys::RSA_JOINT_FIXED as i32,
                body,
                frame_rot: l.frame_rot,
                parent_to_joint: l.parent_to_joint,
                joint_to_com: l.joint_to_com,
                ..Default::default()
            };
            if let Joint::Revolute { axis, limits, actuation, damping, armature } = l.joint {
                raw.joint = sys::RSA_JOINT_REVOLUTE as i32;
                raw.axis = axis;
                if let Some((lo, hi)) = limits {
                    raw.has_limits = 1;
                    raw.lower = lo;
                    raw.upper = hi;
                }
                raw.damping = damping;
                raw.armature = armature;
                match actuation {
                    Actuation::None => raw.actuation = sys::RSA_ACT_NONE as i32,
                    Actuation::Torque { max } => {
                        raw.actuation = sys::RSA_ACT_TORQUE as i32;
                        raw.max_effort = max;
                    }
                    Actuation::Pd { kp, kd, max, limit_stiffness, limit_damping } => {
                        raw.actuation = sys::RSA_ACT_PD as i32;
                        raw.kp = kp;
                        raw.kd = kd;
                        raw.max_effort = max;
                        raw.limit_stiffness = limit_stiffness;
                        raw.limit_damping = limit_damping;
                    }
                    Actuation::Position { kp, kd, max } => {
                        raw.actuation = sys::RSA_ACT_POSITION as i32;
                        raw.kp = kp;
                        raw.kd = kd;
                        raw.max_effort = max;
                    }
                }
            }
            links.push(raw);
        }
        sys::rsa_multibody_desc {
            fixed_base: i32::from(self.fixed_base),
            base,
            base_pos: self.base_pos,
            base_rot: self.base_rot,
            self_collision: i32::from(self.self_collision),
            linear_damping: self.linear_damping,
            angular_damping: self.angular_damping,
            links: links.as_ptr(),
            n_links: links.len() as i32,
            shapes: shapes.as_ptr(),
            n_shapes: shapes.len() as i32,
        }
    }
}

fn mass_desc(b: &BodyDesc, shapes: &mut Vec<sys::rsa_shape_desc>) -> sys::rsa_mass_desc {
    let begin = shapes.len() as i32;
    for s in &b.shapes {
        let (kind, axis, size) = match s.shape {
            Shape::Sphere { radius } => (sys::RSA_SHAPE_SPHERE, 0, [radius, 0.0, 0.0]),
            Shape::Capsule { radius, length, axis } => {
                (sys::RSA_SHAPE_CAPSULE, axis.index(), [radius, length, 0.0])
            }
            Shape::Box { half } => (sys::RSA_SHAPE_BOX, 0, half),
        };
        shapes.push(sys::rsa_shape_desc { kind: kind as i32, axis, size, pos: s.pos, rot: s.rot });
    }
    let (mass, density) = match b.mass {
        Mass::Density(d) => (0.0, d),
        Mass::Total(m) => (m, 0.0),
    };
    sys::rsa_mass_desc {
        mass,
        density,
        inertia: b.inertia.unwrap_or([0.0; 3]),
        friction: b.friction,
        shape_begin: begin,
        shape_count: b.shapes.len() as i32,
    }
}

fn validate_body(item: &str, b: &BodyDesc, massless_ok: bool) -> Result<(), Error> {
    let field = |what: &str| format!("{item}.{what}");
    non_negative(&field("friction"), b.friction)?;
    for (k, s) in b.shapes.iter().enumerate() {
        let name = field(&format!("shapes[{k}]"));
        finite(&name, &s.pos)?;
        rotation(&name, &s.rot)?;
        let ok = match s.shape {
            Shape::Sphere { radius } => radius.is_finite() && radius > 0.0,
            Shape::Capsule { radius, length, .. } => {
                radius.is_finite() && radius > 0.0 && length.is_finite() && length >= 0.0
            }
            Shape::Box { half } => half.iter().all(|h| h.is_finite() && *h > 0.0),
        };
        if !ok {
            return Err(desc_err(
                name,
                format!("{:?}: sizes must be finite and > 0 (capsule length >= 0)", s.shape),
            ));
        }
    }
    let mass_ok = match b.mass {
        Mass::Density(d) => d.is_finite() && d > 0.0 && !b.shapes.is_empty(),
        Mass::Total(m) => m.is_finite() && m > 0.0 && (!b.shapes.is_empty() || b.inertia.is_some()),
    };
    if !mass_ok && !massless_ok {
        return Err(desc_err(
            field("mass"),
            format!(
                "{:?}: need a density > 0 with shapes, or a total mass > 0 with shapes or a given inertia",
                b.mass
            ),
        ));
    }
    if let Some(i) = b.inertia
        && !i.iter().all(|v| v.is_finite() && *v > 0.0)
    {
        return Err(desc_err(field("inertia"), format!("{i:?}: every component must be finite and > 0")));
    }
    Ok(())
}

fn desc_err(item: String, detail: String) -> Error {
    Error::MultiBody { item, detail }
}

fn finite(item: &str, v: &[Real]) -> Result<(), Error> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(desc_err(item.to_string(), format!("{v:?}: must be finite")))
    }
}

fn rotation(item: &str, q: &[Real; 4]) -> Result<(), Error> {
    finite(item, q)?;
    if q.iter().map(|x| x * x).sum::<Real>() < 1e-12 {
        return Err(desc_err(
            item.to_string(),
            format!("{q:?}: a rotation quaternion (x, y, z, w) must be non-zero"),
        ));
    }
    Ok(())
}

fn non_negative(item: &str, v: Real) -> Result<(), Error> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(desc_err(item.to_string(), format!("{v}: must be a finite number >= 0")))
    }
}
