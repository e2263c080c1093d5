//! The scene's things as the offline estimators see them: each PDDL object with its box (if the
//! camera saw it), its detector phrase and caption, and the classes it belongs to. A class is a
//! PDDL type (with its supertypes, from the domain), a detector phrase, the object's name, or a
//! name from the knowledge file's `[classes]` section, whose members are any of those, so
//! `disk = ["green disk", "blue disk"]` makes a class in an untyped domain.

use crate::estimate::objects::Objects;
use crate::knowledge::Knowledge;
use crate::scene::Scene;
use std::collections::BTreeSet;

#[derive(Clone, Debug, PartialEq)]
pub struct Thing {
    pub name: String,
    pub ty: Option<String>,
    /// Lowercase class names, closed under `[classes]` membership and the domain's supertypes.
    pub classes: BTreeSet<String>,
    pub bbox: Option<[f64; 4]>,
    pub phrase: Option<String>,
    pub caption: String,
}

impl Thing {
    /// `spec` is a class name or several joined by `|` (`disk|peg`).
    pub fn is(&self, spec: &str) -> bool {
        spec.split('|').any(|c| self.classes.contains(&c.trim().to_ascii_lowercase()))
    }

    pub fn rect(&self) -> Option<super::spatial::Rect> {
        self.bbox.map(super::spatial::Rect::new)
    }
}

/// The supertypes of `ty` in the domain, `ty` first; cycles (a checker error) stop the walk.
fn type_chain(ty: &str, domain: Option<&pddl::Domain>) -> Vec<String> {
    let mut out = vec![ty.to_ascii_lowercase()];
    let Some(d) = domain else { return out };
    while let Some(parent) = d
        .types
        .iter()
        .find(|t| t.name.key() == *out.last().expect("non-empty"))
        .and_then(|t| t.ty.as_ref())
        .map(|r| r.names()[0].key())
    {
        if out.contains(&parent) {
            break;
        }
        out.push(parent);
    }
    out
}

/// The objects with their boxes and classes, in the object estimator's order.
pub fn things(objects: &Objects, scene: &Scene, knowledge: &Knowledge, domain: Option<&pddl::Domain>) -> Vec<Thing> {
    objects
        .objects
        .iter()
        .map(|o| {
            let det = o.detection.and_then(|i| scene.detections.get(i));
            let mut classes: BTreeSet<String> = BTreeSet::new();
            classes.insert(o.name.to_ascii_lowercase());
            if let Some(t) = &o.ty {
                classes.extend(type_chain(t, domain));
            }
            if let Some(d) = det {
                classes.insert(d.phrase.trim().to_ascii_lowercase());
            }
            // `[classes]` members may name other classes: grow to a fixpoint.
            loop {
                let before = classes.len();
                for (class, members) in &knowledge.classes {
                    if members.iter().any(|m| classes.contains(&m.trim().to_ascii_lowercase())) {
                        classes.insert(class.to_ascii_lowercase());
                    }
                }
                if classes.len() == before {
                    break;
                }
            }
            Thing {
                name: o.name.clone(),
                ty: o.ty.clone(),
                classes,
                bbox: det.map(|d| d.bbox),
                phrase: det.map(|d| d.phrase.clone()),
                caption: det.map(|d| d.caption.clone()).unwrap_or_default(),
            }
        })
        .collect()
}
